//! PCD v0.7 (the Point Cloud Library's format): `DATA ascii`, `binary` (row-major packed
//! points) and `binary_compressed` (two little-endian `u32` sizes, then LZF of the points
//! stored field by field). Fields `x y z`, `normal_x normal_y normal_z` and a packed
//! `rgb`/`rgba` (4 bytes, `0x00RRGGBB` in the bits of a float or an unsigned int) are read;
//! other fields are skipped.

use super::{checked_count, lzf, RawScan};
use crate::error::{CalibError, Result};

/// Largest `COUNT` of one field.
const MAX_COUNT: usize = 1 << 16;

fn err(why: impl std::fmt::Display) -> CalibError {
    CalibError::InvalidArgument(format!("PCD: {why}"))
}

/// The body layout.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Data {
    /// One text line per point.
    Ascii,
    /// Packed little-endian rows.
    Binary,
    /// LZF-compressed columns.
    Compressed,
}

#[derive(Debug)]
struct Field {
    name: String,
    size: usize,
    kind: u8,
    count: usize,
}

impl Field {
    fn bytes(&self) -> usize {
        self.size * self.count
    }

    /// The first element of this field from its little-endian bytes.
    fn decode(&self, b: &[u8]) -> f64 {
        let mut a8 = [0u8; 8];
        a8[..self.size].copy_from_slice(&b[..self.size]);
        let u = u64::from_le_bytes(a8);
        match (self.kind, self.size) {
            (b'F', 4) => f32::from_bits(u as u32) as f64,
            (b'F', _) => f64::from_bits(u),
            (b'I', 1) => u as u8 as i8 as f64,
            (b'I', 2) => u as u16 as i16 as f64,
            (b'I', 4) => u as u32 as i32 as f64,
            (b'I', _) => u as i64 as f64,
            _ => u as f64,
        }
    }

    /// A packed colour field's 32 bits.
    fn colour_bits(&self, b: &[u8]) -> u32 {
        u32::from_le_bytes([b[0], b[1], b[2], b[3]])
    }

    /// A packed colour's 32 bits from its text (a float's bits for `F`, else an integer).
    fn colour_bits_text(&self, t: &str) -> Option<u32> {
        if self.kind == b'F' {
            t.parse::<f32>().ok().map(f32::to_bits)
        } else {
            t.parse::<u32>()
                .ok()
                .or_else(|| t.parse::<f64>().ok().map(|v| v as u32))
        }
    }
}

/// Where the wanted fields are: index into the field list.
struct Columns {
    xyz: [usize; 3],
    normal: Option<[usize; 3]>,
    color: Option<usize>,
}

struct Header {
    fields: Vec<Field>,
    points: usize,
    data: Data,
}

fn header(bytes: &[u8]) -> Result<(Header, &[u8])> {
    let mut fields: Vec<String> = Vec::new();
    let (mut sizes, mut kinds, mut counts) = (Vec::new(), Vec::new(), None);
    let (mut width, mut height, mut points) = (None, 1usize, None);
    let mut pos = 0;
    let mut line_no = 0;
    loop {
        line_no += 1;
        let nl = bytes[pos..]
            .iter()
            .position(|&b| b == b'\n')
            .ok_or_else(|| err("the header has no DATA line"))?;
        let line = std::str::from_utf8(&bytes[pos..pos + nl])
            .map_err(|_| err(format!("header line {line_no} is not text")))?
            .trim();
        pos += nl + 1;
        let w: Vec<&str> = line.split_whitespace().collect();
        let at = |why: String| err(format!("header line {line_no}: {why}"));
        let int = |t: &str| -> Result<usize> {
            t.parse::<usize>()
                .map_err(|_| at(format!("'{t}' is not a count")))
        };
        match w.split_first() {
            None => {}
            Some((k, _)) if k.starts_with('#') => {}
            Some((&"VERSION", _)) | Some((&"VIEWPOINT", _)) => {}
            Some((&"FIELDS", rest)) => fields = rest.iter().map(|s| s.to_string()).collect(),
            Some((&"SIZE", rest)) => sizes = rest.iter().map(|t| int(t)).collect::<Result<_>>()?,
            Some((&"TYPE", rest)) => {
                kinds = rest
                    .iter()
                    .map(|t| match *t {
                        "F" | "I" | "U" => Ok(t.as_bytes()[0]),
                        _ => Err(at(format!("unknown TYPE '{t}'"))),
                    })
                    .collect::<Result<_>>()?
            }
            Some((&"COUNT", rest)) => {
                counts = Some(rest.iter().map(|t| int(t)).collect::<Result<Vec<_>>>()?)
            }
            Some((&"WIDTH", [v])) => width = Some(int(v)?),
            Some((&"HEIGHT", [v])) => height = int(v)?,
            Some((&"POINTS", [v])) => points = Some(int(v)?),
            Some((&"DATA", [d])) => {
                let data = match *d {
                    "ascii" => Data::Ascii,
                    "binary" => Data::Binary,
                    "binary_compressed" => Data::Compressed,
                    _ => return Err(at(format!("unknown DATA '{d}'"))),
                };
                let counts = counts.unwrap_or_else(|| vec![1; fields.len()]);
                if sizes.len() != fields.len()
                    || kinds.len() != fields.len()
                    || counts.len() != fields.len()
                {
                    return Err(err(format!(
                        "{} FIELDS but {} SIZE, {} TYPE and {} COUNT entries",
                        fields.len(),
                        sizes.len(),
                        kinds.len(),
                        counts.len()
                    )));
                }
                let fields: Vec<Field> = fields
                    .into_iter()
                    .zip(sizes)
                    .zip(kinds)
                    .zip(counts)
                    .map(|(((name, size), kind), count)| Field {
                        name,
                        size,
                        kind,
                        count,
                    })
                    .collect();
                for f in &fields {
                    let ok = match f.kind {
                        b'F' => matches!(f.size, 4 | 8),
                        _ => matches!(f.size, 1 | 2 | 4 | 8),
                    };
                    if !ok || f.count == 0 || f.count > MAX_COUNT {
                        return Err(err(format!(
                            "field '{}': unsupported SIZE {} / TYPE {} / COUNT {}",
                            f.name, f.size, f.kind as char, f.count
                        )));
                    }
                }
                let from_shape = width.map(|w| w.saturating_mul(height));
                let points = points
                    .or(from_shape)
                    .ok_or_else(|| err("neither POINTS nor WIDTH is given"))?;
                return Ok((
                    Header {
                        fields,
                        points,
                        data,
                    },
                    &bytes[pos..],
                ));
            }
            Some((k, _)) => return Err(at(format!("cannot parse '{k}' line '{line}'"))),
        }
    }
}

fn columns(fields: &[Field]) -> Result<Columns> {
    let find = |n: &str| fields.iter().position(|f| f.name == n);
    let three = |a: &str, b: &str, c: &str| Some([find(a)?, find(b)?, find(c)?]);
    let xyz = three("x", "y", "z").ok_or_else(|| err("the FIELDS lack x, y and z"))?;
    let color = find("rgb")
        .or_else(|| find("rgba"))
        .filter(|&k| fields[k].size == 4);
    Ok(Columns {
        xyz,
        normal: three("normal_x", "normal_y", "normal_z"),
        color,
    })
}

/// Parses a PCD file.
pub(super) fn parse(bytes: &[u8]) -> Result<RawScan> {
    let (h, body) = header(bytes)?;
    let cols = columns(&h.fields)?;
    let row: usize = h.fields.iter().map(Field::bytes).sum();
    let n = match h.data {
        Data::Ascii => checked_count("PCD", h.points, h.fields.len(), body.len())?,
        Data::Binary => checked_count("PCD", h.points, row, body.len())?,
        Data::Compressed => checked_count("PCD", h.points, 0, 0)?,
    };
    let mut raw = RawScan {
        points: Vec::with_capacity(n),
        normals: cols.normal.map(|_| Vec::with_capacity(n)),
        colors: cols.color.map(|_| Vec::with_capacity(n)),
        faces: Vec::new(),
    };
    match h.data {
        Data::Ascii => parse_ascii(&h, &cols, body, &mut raw)?,
        Data::Binary => {
            let offs = offsets(&h.fields, |f| f.bytes());
            for r in 0..n {
                let b = &body[r * row..(r + 1) * row];
                push(&h.fields, &cols, &mut raw, |k| &b[offs[k]..]);
            }
        }
        Data::Compressed => {
            let word = |o: usize| -> Result<usize> {
                let b = body
                    .get(o..o + 4)
                    .ok_or_else(|| err("truncated: the compressed sizes are missing"))?;
                Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
            };
            let (csize, usize_) = (word(0)?, word(4)?);
            if Some(usize_) != n.checked_mul(row) {
                return Err(err(format!(
                    "the compressed block holds {usize_} bytes, not {n} points of {row} bytes"
                )));
            }
            let data = body
                .get(8..8 + csize)
                .ok_or_else(|| err(format!("truncated: {csize} compressed bytes announced")))?;
            let cols_data = lzf::decompress(data, usize_)?;
            // Column k of the block starts at n times the bytes of the fields before it.
            let starts = offsets(&h.fields, |f| n * f.bytes());
            for r in 0..n {
                push(&h.fields, &cols, &mut raw, |k| {
                    &cols_data[starts[k] + r * h.fields[k].bytes()..]
                });
            }
        }
    }
    Ok(raw)
}

/// Running sums of `size` over the fields.
fn offsets(fields: &[Field], size: impl Fn(&Field) -> usize) -> Vec<usize> {
    fields
        .iter()
        .scan(0, |acc, f| {
            let o = *acc;
            *acc += size(f);
            Some(o)
        })
        .collect()
}

/// Appends one binary point; `at(k)` gives the bytes of field `k` of this point.
fn push<'a>(fields: &[Field], c: &Columns, raw: &mut RawScan, at: impl Fn(usize) -> &'a [u8]) {
    raw.points.push(c.xyz.map(|k| fields[k].decode(at(k))));
    if let (Some(nk), Some(out)) = (c.normal, raw.normals.as_mut()) {
        out.push(nk.map(|k| fields[k].decode(at(k))));
    }
    if let (Some(k), Some(out)) = (c.color, raw.colors.as_mut()) {
        out.push(unpack(fields[k].colour_bits(at(k))));
    }
}

fn unpack(bits: u32) -> [u8; 3] {
    [(bits >> 16) as u8, (bits >> 8) as u8, bits as u8]
}

fn parse_ascii(h: &Header, c: &Columns, body: &[u8], raw: &mut RawScan) -> Result<()> {
    let text = std::str::from_utf8(body).map_err(|_| err("an ASCII body that is not text"))?;
    // Token index of each field's first element.
    let first = offsets(&h.fields, |f| f.count);
    let width: usize = h.fields.iter().map(|f| f.count).sum();
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    for r in 0..h.points {
        let line = lines.next().ok_or_else(|| {
            err(format!(
                "truncated: {} points announced, {r} found",
                h.points
            ))
        })?;
        let t: Vec<&str> = line.split_whitespace().collect();
        if t.len() < width {
            return Err(err(format!(
                "truncated or short line: point {r} has {} values, the fields need {width}",
                t.len()
            )));
        }
        let num = |k: usize| -> Result<f64> {
            let s = t[first[k]];
            // PCL writes invalid points as "nan".
            s.parse::<f64>()
                .map_err(|_| err(format!("point {r}: bad number '{s}'")))
        };
        raw.points
            .push([num(c.xyz[0])?, num(c.xyz[1])?, num(c.xyz[2])?]);
        if let (Some(nk), Some(out)) = (c.normal, raw.normals.as_mut()) {
            out.push([num(nk[0])?, num(nk[1])?, num(nk[2])?]);
        }
        if let (Some(k), Some(out)) = (c.color, raw.colors.as_mut()) {
            let s = t[first[k]];
            let bits = h.fields[k]
                .colour_bits_text(s)
                .ok_or_else(|| err(format!("point {r}: bad colour '{s}'")))?;
            out.push(unpack(bits));
        }
    }
    Ok(())
}

/// Encodes a PCD file: coordinates and normals as `F 4` (float32, the type PCL and Open3D
/// read back; Open3D's binary reader has no `F 8`), a packed `rgb` as `F 4`.
pub(super) fn write(s: &RawScan, data: Data) -> Result<Vec<u8>> {
    let n = s.points.len();
    let mut names = vec!["x", "y", "z"];
    if s.normals.is_some() {
        names.extend(["normal_x", "normal_y", "normal_z"]);
    }
    let nf = names.len();
    if s.colors.is_some() {
        names.push("rgb");
    }
    let sizes = vec!["4"; names.len()];
    let mut h = String::from("# .PCD v0.7 - Point Cloud Data file format (written by rotcal)\n");
    h += "VERSION 0.7\n";
    h += &format!("FIELDS {}\n", names.join(" "));
    h += &format!("SIZE {}\n", sizes.join(" "));
    h += &format!("TYPE {}\n", vec!["F"; names.len()].join(" "));
    h += &format!("COUNT {}\n", vec!["1"; names.len()].join(" "));
    h += &format!("WIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\n");
    h += match data {
        Data::Ascii => "DATA ascii\n",
        Data::Binary => "DATA binary\n",
        Data::Compressed => "DATA binary_compressed\n",
    };
    let mut out = h.into_bytes();
    let floats = |i: usize| -> Vec<f32> {
        let mut v: Vec<f32> = s.points[i].iter().map(|&x| x as f32).collect();
        if let Some(ns) = &s.normals {
            v.extend(ns[i].iter().map(|&x| x as f32));
        }
        v
    };
    let rgb = |i: usize| -> Option<u32> {
        s.colors.as_ref().map(|c| {
            let [r, g, b] = c[i];
            u32::from(r) << 16 | u32::from(g) << 8 | u32::from(b)
        })
    };
    match data {
        Data::Ascii => {
            for i in 0..n {
                let mut line: Vec<String> = floats(i)
                    .iter()
                    .map(|&v| format!("{:?}", f64::from(v)))
                    .collect();
                if let Some(bits) = rgb(i) {
                    line.push(format!("{:e}", f32::from_bits(bits)));
                }
                out.extend_from_slice(line.join(" ").as_bytes());
                out.push(b'\n');
            }
        }
        Data::Binary => {
            for i in 0..n {
                for v in floats(i) {
                    out.extend_from_slice(&v.to_le_bytes());
                }
                if let Some(bits) = rgb(i) {
                    out.extend_from_slice(&bits.to_le_bytes());
                }
            }
        }
        Data::Compressed => {
            let mut cols = Vec::with_capacity(n * (4 * nf + 4));
            for k in 0..nf {
                for i in 0..n {
                    let v = match (k, &s.normals) {
                        (0..3, _) => s.points[i][k],
                        (_, Some(ns)) => ns[i][k - 3],
                        (_, None) => 0.0,
                    };
                    cols.extend_from_slice(&(v as f32).to_le_bytes());
                }
            }
            for i in 0..n {
                if let Some(bits) = rgb(i) {
                    cols.extend_from_slice(&bits.to_le_bytes());
                }
            }
            let packed = lzf::compress(&cols);
            let too_big = || {
                err(format!(
                    "{} bytes do not fit a compressed block",
                    cols.len()
                ))
            };
            let size = |b: usize| u32::try_from(b).map_err(|_| too_big());
            out.extend_from_slice(&size(packed.len())?.to_le_bytes());
            out.extend_from_slice(&size(cols.len())?.to_le_bytes());
            out.extend_from_slice(&packed);
        }
    }
    Ok(out)
}
