//! PLY (Turk 1994): the header's elements and properties, ASCII and binary bodies. The
//! `vertex` element's `x y z`, `nx ny nz` and `red green blue` are read (any scalar type;
//! float colours in 0..1 are scaled to 0..255), and the `face` element's `vertex_indices`
//! (or `vertex_index`) lists, as triangle fans; every other element and property is parsed
//! and skipped. Point clouds (scan files) and meshes share this reader.

/// Largest element count a PLY header may announce.
pub const MAX_ELEMENTS: usize = 100_000_000;

type Result<T> = std::result::Result<T, String>;

fn err(why: impl std::fmt::Display) -> String {
    format!("PLY: {why}")
}

/// A header's element count, checked against `max` and against the bytes left when each
/// element needs at least `min_bytes` of them. `format` names the file kind in errors.
pub fn checked_count(
    format: &str,
    count: usize,
    max: usize,
    min_bytes: usize,
    left: usize,
) -> Result<usize> {
    if count > max {
        return Err(format!(
            "{format}: the header announces {count} points, over the {max} limit"
        ));
    }
    if count.saturating_mul(min_bytes) > left {
        return Err(format!(
            "{format}: truncated: the header announces {count} points of at least {min_bytes} \
             bytes, {left} bytes follow"
        ));
    }
    Ok(count)
}

/// What a PLY file holds: vertex positions with optional normals and colours, and faces.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlyData {
    /// Vertex positions, in the file's unit.
    pub points: Vec<[f64; 3]>,
    /// Vertex normals, when the file has `nx ny nz`.
    pub normals: Option<Vec<[f64; 3]>>,
    /// Vertex colours, when the file has `red green blue` (or `r g b`).
    pub colors: Option<Vec<[u8; 3]>>,
    /// Triangles (polygons split into fans), vertex indices checked in range.
    pub faces: Vec<[u32; 3]>,
}

/// A scalar property type.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(s: &str) -> Result<Self> {
        Ok(match s {
            "char" | "int8" => Self::I8,
            "uchar" | "uint8" => Self::U8,
            "short" | "int16" => Self::I16,
            "ushort" | "uint16" => Self::U16,
            "int" | "int32" => Self::I32,
            "uint" | "uint32" => Self::U32,
            "float" | "float32" => Self::F32,
            "double" | "float64" => Self::F64,
            _ => return Err(err(format!("unknown property type '{s}'"))),
        })
    }

    fn size(self) -> usize {
        match self {
            Self::I8 | Self::U8 => 1,
            Self::I16 | Self::U16 => 2,
            Self::I32 | Self::U32 | Self::F32 => 4,
            Self::F64 => 8,
        }
    }

    /// Decodes one value from exactly `size()` bytes.
    fn decode(self, b: &[u8], little: bool) -> f64 {
        macro_rules! num {
            ($t:ty, $n:literal) => {{
                let mut a = [0u8; $n];
                a.copy_from_slice(b);
                (if little {
                    <$t>::from_le_bytes(a)
                } else {
                    <$t>::from_be_bytes(a)
                }) as f64
            }};
        }
        match self {
            Self::I8 => b[0] as i8 as f64,
            Self::U8 => b[0] as f64,
            Self::I16 => num!(i16, 2),
            Self::U16 => num!(u16, 2),
            Self::I32 => num!(i32, 4),
            Self::U32 => num!(u32, 4),
            Self::F32 => num!(f32, 4),
            Self::F64 => num!(f64, 8),
        }
    }
}

#[derive(Debug)]
struct Property {
    name: String,
    /// `Some(count type)` for a list property.
    list: Option<Scalar>,
    kind: Scalar,
}

#[derive(Debug)]
struct Element {
    name: String,
    count: usize,
    props: Vec<Property>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Encoding {
    Ascii,
    Binary { little: bool },
}

/// Where each wanted vertex property sits in a row.
#[derive(Debug, Default)]
struct Columns {
    xyz: [usize; 3],
    normal: Option<[usize; 3]>,
    color: Option<([usize; 3], Scalar)>,
}

impl Columns {
    fn of(e: &Element) -> Result<Self> {
        let find = |n: &str| e.props.iter().position(|p| p.name == n && p.list.is_none());
        let three = |names: [&str; 3]| -> Option<[usize; 3]> {
            Some([find(names[0])?, find(names[1])?, find(names[2])?])
        };
        let xyz = three(["x", "y", "z"])
            .ok_or_else(|| err("the vertex element has no scalar x, y and z properties"))?;
        let color = three(["red", "green", "blue"])
            .or_else(|| three(["r", "g", "b"]))
            .map(|c| (c, e.props[c[0]].kind));
        Ok(Self {
            xyz,
            normal: three(["nx", "ny", "nz"]),
            color,
        })
    }
}

/// Parses a PLY file.
pub fn parse(bytes: &[u8]) -> Result<PlyData> {
    let (encoding, elements, body) = header(bytes)?;
    let mut raw = PlyData::default();
    let mut rest = body;
    let mut seen_vertex = false;
    for e in &elements {
        let is_vertex = e.name == "vertex" && !seen_vertex;
        let cols = if is_vertex {
            seen_vertex = true;
            Some(Columns::of(e)?)
        } else {
            None
        };
        let min_row: usize = e
            .props
            .iter()
            .map(|p| p.list.map_or(p.kind.size(), Scalar::size))
            .sum();
        let min_row = match encoding {
            Encoding::Ascii => e.props.len(),
            Encoding::Binary { .. } => min_row,
        };
        let count = checked_count(
            &format!("PLY element '{}'", e.name),
            e.count,
            MAX_ELEMENTS,
            min_row,
            rest.len(),
        )?;
        let mut row = vec![0.0; e.props.len()];
        // The vertex-index list of the (first) face element, read into `polygon` per row.
        let indices = (e.name == "face" && raw.faces.is_empty())
            .then(|| {
                e.props.iter().position(|p| {
                    p.list.is_some() && (p.name == "vertex_indices" || p.name == "vertex_index")
                })
            })
            .flatten();
        let mut polygon = Vec::new();
        if let Some(c) = &cols {
            raw.points.reserve(count);
            raw.normals = c.normal.map(|_| Vec::with_capacity(count));
            raw.colors = c.color.map(|_| Vec::with_capacity(count));
        }
        let mut ascii = match encoding {
            Encoding::Ascii => Some(AsciiRows::new(rest)?),
            Encoding::Binary { .. } => None,
        };
        let little = encoding == Encoding::Binary { little: true };
        for r in 0..count {
            match &mut ascii {
                Some(a) => a.row(e, &mut row, r, indices, &mut polygon)?,
                None => rest = binary_row(rest, e, &mut row, little, r, indices, &mut polygon)?,
            }
            if indices.is_some() {
                fan(&polygon, raw.points.len(), r, &mut raw.faces)?;
            }
            if let Some(c) = &cols {
                raw.points.push(c.xyz.map(|k| row[k]));
                if let (Some(n), Some(out)) = (c.normal, raw.normals.as_mut()) {
                    out.push(n.map(|k| row[k]));
                }
                if let (Some((k, kind)), Some(out)) = (c.color, raw.colors.as_mut()) {
                    out.push(k.map(|k| colour(row[k], kind)));
                }
            }
        }
        if let Some(a) = ascii {
            rest = a.rest();
        }
    }
    if !seen_vertex {
        return Err(err("no vertex element"));
    }
    Ok(raw)
}

/// Splits polygon `r` (vertex indices as read) into the triangle fan of its first vertex.
fn fan(polygon: &[f64], vertices: usize, r: usize, faces: &mut Vec<[u32; 3]>) -> Result<()> {
    if polygon.len() < 3 {
        return Err(err(format!("face {r} has {} vertices", polygon.len())));
    }
    let index = |v: f64| -> Result<u32> {
        if v >= 0.0 && v.fract() == 0.0 && (v as usize) < vertices {
            Ok(v as u32)
        } else {
            Err(err(format!(
                "face {r} names vertex {v}, but there are {vertices} vertices"
            )))
        }
    };
    let first = index(polygon[0])?;
    for pair in polygon[1..].windows(2) {
        faces.push([first, index(pair[0])?, index(pair[1])?]);
    }
    Ok(())
}

/// A colour channel as 0..255: integers clamped, floats taken as 0..1.
fn colour(v: f64, kind: Scalar) -> u8 {
    let v = match kind {
        Scalar::F32 | Scalar::F64 => v * 255.0,
        _ => v,
    };
    if v.is_finite() {
        v.round().clamp(0.0, 255.0) as u8
    } else {
        0
    }
}

/// Parses the header: encoding, elements, and the body after `end_header`.
fn header(bytes: &[u8]) -> Result<(Encoding, Vec<Element>, &[u8])> {
    const END: &[u8] = b"\nend_header";
    let end = bytes
        .windows(END.len())
        .position(|w| w == END)
        .ok_or_else(|| err("no 'end_header' line"))?;
    let mut body_start = end + END.len();
    let end = end + 1;
    // The header's last line ends with LF or CR LF.
    if bytes.get(body_start) == Some(&b'\r') {
        body_start += 1;
    }
    if bytes.get(body_start) == Some(&b'\n') {
        body_start += 1;
    }
    let text = std::str::from_utf8(&bytes[..end]).map_err(|_| err("header is not text"))?;
    let mut lines = text.lines().map(str::trim);
    if lines.next() != Some("ply") {
        return Err(err("the first line is not 'ply'"));
    }
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    for (k, line) in lines.enumerate() {
        let w: Vec<&str> = line.split_whitespace().collect();
        let at = |why: String| err(format!("header line {}: {why}", k + 2));
        match w.as_slice() {
            [] | ["comment", ..] | ["obj_info", ..] => {}
            ["format", f, _version] => {
                encoding = Some(match *f {
                    "ascii" => Encoding::Ascii,
                    "binary_little_endian" => Encoding::Binary { little: true },
                    "binary_big_endian" => Encoding::Binary { little: false },
                    _ => return Err(at(format!("unknown format '{f}'"))),
                })
            }
            ["element", name, count] => elements.push(Element {
                name: name.to_string(),
                count: count
                    .parse()
                    .map_err(|_| at(format!("bad element count '{count}'")))?,
                props: Vec::new(),
            }),
            ["property", "list", ct, it, name] => elements
                .last_mut()
                .ok_or_else(|| at("a property before any element".into()))?
                .props
                .push(Property {
                    name: name.to_string(),
                    list: Some(Scalar::parse(ct)?),
                    kind: Scalar::parse(it)?,
                }),
            ["property", t, name] => elements
                .last_mut()
                .ok_or_else(|| at("a property before any element".into()))?
                .props
                .push(Property {
                    name: name.to_string(),
                    list: None,
                    kind: Scalar::parse(t)?,
                }),
            _ => return Err(at(format!("cannot parse '{line}'"))),
        }
    }
    let encoding = encoding.ok_or_else(|| err("no 'format' line"))?;
    Ok((encoding, elements, &bytes[body_start..]))
}

/// Reads one binary row of `e` into `row` (list properties are skipped, their slot 0; the
/// values of list property `keep`, if any, go to `list`).
fn binary_row<'a>(
    mut b: &'a [u8],
    e: &Element,
    row: &mut [f64],
    little: bool,
    r: usize,
    keep: Option<usize>,
    list: &mut Vec<f64>,
) -> Result<&'a [u8]> {
    let short = || err(format!("truncated in row {r} of element '{}'", e.name));
    for (k, (slot, p)) in row.iter_mut().zip(&e.props).enumerate() {
        match p.list {
            None => {
                let n = p.kind.size();
                let v = b.get(..n).ok_or_else(short)?;
                *slot = p.kind.decode(v, little);
                b = &b[n..];
            }
            Some(ct) => {
                let cv = b.get(..ct.size()).ok_or_else(short)?;
                let count = ct.decode(cv, little);
                if !(count >= 0.0 && count.fract() == 0.0) {
                    return Err(err(format!("bad list length {count} in row {r}")));
                }
                let n = p.kind.size();
                let values = b
                    .get(ct.size()..ct.size() + count as usize * n)
                    .ok_or_else(short)?;
                if keep == Some(k) {
                    list.clear();
                    list.extend(values.chunks_exact(n).map(|v| p.kind.decode(v, little)));
                }
                b = &b[ct.size() + values.len()..];
                *slot = 0.0;
            }
        }
    }
    Ok(b)
}

/// ASCII rows: one line per row, whitespace-separated values.
struct AsciiRows<'a> {
    /// The text not read yet.
    rest: &'a str,
}

impl<'a> AsciiRows<'a> {
    fn new(b: &'a [u8]) -> Result<Self> {
        let text = std::str::from_utf8(b).map_err(|_| err("an ASCII body that is not text"))?;
        Ok(Self { rest: text })
    }

    fn row(
        &mut self,
        e: &Element,
        row: &mut [f64],
        r: usize,
        keep: Option<usize>,
        list: &mut Vec<f64>,
    ) -> Result<()> {
        let line = loop {
            if self.rest.is_empty() {
                return Err(err(format!(
                    "truncated: element '{}' ends at row {r}",
                    e.name
                )));
            }
            let (l, rest) = self.rest.split_once('\n').unwrap_or((self.rest, ""));
            self.rest = rest;
            if !l.trim().is_empty() {
                break l;
            }
        };
        let mut it = line.split_whitespace();
        let mut next = || -> Result<f64> {
            let t = it
                .next()
                .ok_or_else(|| err(format!("row {r} of element '{}' is short", e.name)))?;
            t.parse::<f64>()
                .map_err(|_| err(format!("row {r} of element '{}': bad number '{t}'", e.name)))
        };
        for (k, (slot, p)) in row.iter_mut().zip(&e.props).enumerate() {
            match p.list {
                None => *slot = next()?,
                Some(_) => {
                    let count = next()?;
                    if !(count >= 0.0 && count.fract() == 0.0) {
                        return Err(err(format!("bad list length {count} in row {r}")));
                    }
                    if keep == Some(k) {
                        list.clear();
                    }
                    for _ in 0..count as usize {
                        let v = next()?;
                        if keep == Some(k) {
                            list.push(v);
                        }
                    }
                    *slot = 0.0;
                }
            }
        }
        Ok(())
    }

    /// The bytes after the rows read so far.
    fn rest(self) -> &'a [u8] {
        self.rest.as_bytes()
    }
}

/// Encodes a PLY point cloud: `double` coordinates and normals, `uchar` colours (faces are
/// not written).
pub fn write(s: &PlyData, binary: bool) -> Vec<u8> {
    let n = s.points.len();
    let mut h = String::from("ply\n");
    h += if binary {
        "format binary_little_endian 1.0\n"
    } else {
        "format ascii 1.0\n"
    };
    h += "comment written by rotcal\n";
    h += &format!("element vertex {n}\n");
    for c in ["x", "y", "z"] {
        h += &format!("property double {c}\n");
    }
    if s.normals.is_some() {
        for c in ["nx", "ny", "nz"] {
            h += &format!("property double {c}\n");
        }
    }
    if s.colors.is_some() {
        for c in ["red", "green", "blue"] {
            h += &format!("property uchar {c}\n");
        }
    }
    h += "end_header\n";
    let mut out = h.into_bytes();
    for i in 0..n {
        let mut vals: Vec<f64> = s.points[i].to_vec();
        if let Some(ns) = &s.normals {
            vals.extend_from_slice(&ns[i]);
        }
        if binary {
            for v in &vals {
                out.extend_from_slice(&v.to_le_bytes());
            }
            if let Some(c) = &s.colors {
                out.extend_from_slice(&c[i]);
            }
        } else {
            let mut line: Vec<String> = vals.iter().map(|v| format!("{v:?}")).collect();
            if let Some(c) = &s.colors {
                line.extend(c[i].iter().map(u8::to_string));
            }
            out.extend_from_slice(line.join(" ").as_bytes());
            out.push(b'\n');
        }
    }
    out
}
