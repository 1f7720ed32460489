//! The mesh reader on one box written in every format, and on broken files.

use super::*;

/// A 0.2 x 0.3 x 0.4 box with one corner at `o`, outward faces.
fn cuboid(o: [f64; 3]) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let (a, b, c) = (0.2, 0.3, 0.4);
    let v = (0..8)
        .map(|i| {
            [
                o[0] + a * f64::from(i & 1),
                o[1] + b * f64::from((i >> 1) & 1),
                o[2] + c * f64::from((i >> 2) & 1),
            ]
        })
        .collect();
    let t = vec![
        [0, 2, 1],
        [1, 2, 3],
        [4, 5, 6],
        [5, 7, 6],
        [0, 1, 4],
        [1, 5, 4],
        [2, 6, 3],
        [3, 6, 7],
        [0, 4, 2],
        [2, 4, 6],
        [1, 3, 5],
        [3, 7, 5],
    ];
    (v, t)
}

fn ascii_stl(v: &[[f64; 3]], t: &[[u32; 3]]) -> String {
    let mut s = String::from("solid box\n");
    for f in t {
        s += "  facet normal 0 0 0\n    outer loop\n";
        for &i in f {
            let p = v[i as usize];
            s += &format!("      vertex {} {} {}\n", p[0], p[1], p[2]);
        }
        s += "    endloop\n  endfacet\n";
    }
    s + "endsolid box\n"
}

fn binary_stl(v: &[[f64; 3]], t: &[[u32; 3]]) -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b.extend_from_slice(&(t.len() as u32).to_le_bytes());
    for f in t {
        b.extend_from_slice(&[0u8; 12]);
        for &i in f {
            for c in v[i as usize] {
                b.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
        b.extend_from_slice(&[0u8; 2]);
    }
    b
}

fn obj(v: &[[f64; 3]], t: &[[u32; 3]]) -> String {
    let mut s = String::from("# box\nmtllib box.mtl\no box\n");
    for p in v {
        s += &format!("v {} {} {}\n", p[0], p[1], p[2]);
    }
    for f in t {
        s += &format!("f {} {} {}\n", f[0] + 1, f[1] + 1, f[2] + 1);
    }
    s
}

fn ply_ascii(v: &[[f64; 3]], t: &[[u32; 3]]) -> String {
    let mut s = format!(
        "ply\nformat ascii 1.0\nelement vertex {}\nproperty float x\nproperty float y\n\
         property float z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
        v.len(),
        t.len() / 2
    );
    for p in v {
        s += &format!("{} {} {}\n", p[0], p[1], p[2]);
    }
    // Quads: each pair of triangles of a side as one polygon (a fan of two).
    for pair in t.chunks(2) {
        let [a, b, c] = pair[0];
        let d = pair[1]
            .into_iter()
            .find(|i| ![a, b, c].contains(i))
            .unwrap();
        // The quad a-b-d-c or a-d-b-… depends on the split; recover the cyclic order.
        let quad = quad_order(pair[0], pair[1], d);
        let _ = (b, c);
        s += &format!("4 {} {} {} {}\n", quad[0], quad[1], quad[2], quad[3]);
    }
    s
}

/// The cyclic order of the quad made of two triangles sharing an edge, keeping the
/// orientation of the first.
fn quad_order(t0: [u32; 3], t1: [u32; 3], extra: u32) -> [u32; 4] {
    // The shared edge is the one of t0 whose reverse appears in t1.
    for k in 0..3 {
        let (p, q) = (t0[k], t0[(k + 1) % 3]);
        let r = t0[(k + 2) % 3];
        if t1.contains(&p) && t1.contains(&q) {
            return [r, p, extra, q];
        }
    }
    unreachable!("the triangles share an edge")
}

fn ply_binary(v: &[[f64; 3]], t: &[[u32; 3]], little: bool) -> Vec<u8> {
    let mut b = format!(
        "ply\nformat binary_{}_endian 1.0\nelement vertex {}\nproperty double x\n\
         property double y\nproperty double z\nelement face {}\n\
         property list uchar uint vertex_index\nend_header\n",
        if little { "little" } else { "big" },
        v.len(),
        t.len()
    )
    .into_bytes();
    for p in v {
        for c in p {
            b.extend_from_slice(&if little {
                c.to_le_bytes()
            } else {
                c.to_be_bytes()
            });
        }
    }
    for f in t {
        b.push(3);
        for i in f {
            b.extend_from_slice(&if little {
                i.to_le_bytes()
            } else {
                i.to_be_bytes()
            });
        }
    }
    b
}

/// A Collada file in millimetres with the box translated by a node transform.
fn collada_mm(v: &[[f64; 3]], t: &[[u32; 3]], offset_mm: [f64; 3]) -> String {
    let pos: Vec<String> = v
        .iter()
        .flat_map(|p| p.iter().map(|c| format!("{}", c * 1000.0)))
        .collect();
    let idx: Vec<String> = t.iter().flatten().map(u32::to_string).collect();
    format!(
        r##"<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="millimeter" meter="0.001"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries>
    <geometry id="box-mesh" name="box">
      <mesh>
        <source id="box-pos">
          <float_array id="box-pos-array" count="{n}">{pos}</float_array>
          <technique_common>
            <accessor source="#box-pos-array" count="{nv}" stride="3">
              <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
            </accessor>
          </technique_common>
        </source>
        <vertices id="box-verts"><input semantic="POSITION" source="#box-pos"/></vertices>
        <triangles count="{nt}">
          <input semantic="VERTEX" source="#box-verts" offset="0"/>
          <p>{idx}</p>
        </triangles>
      </mesh>
    </geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="scene">
      <node id="box-node">
        <translate>{ox} {oy} {oz}</translate>
        <instance_geometry url="#box-mesh"/>
      </node>
    </visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
"##,
        n = pos.len(),
        pos = pos.join(" "),
        nv = v.len(),
        nt = t.len(),
        idx = idx.join(" "),
        ox = offset_mm[0],
        oy = offset_mm[1],
        oz = offset_mm[2],
    )
}

fn assert_box(m: &TriMesh, lo: [f64; 3], what: &str) {
    let tol = 1e-5; // f32 storage (Collada: millimetres scaled to metres in f32)
    assert!(
        (m.volume() - 0.024).abs() < tol,
        "{what}: volume {}",
        m.volume()
    );
    let area = 2.0 * (0.2 * 0.3 + 0.2 * 0.4 + 0.3 * 0.4);
    assert!((m.area() - area).abs() < tol, "{what}: area {}", m.area());
    let (a, b) = m.aabb();
    for k in 0..3 {
        assert!((a[k] - lo[k]).abs() < tol, "{what}: min {a}");
        assert!(
            (b[k] - lo[k] - [0.2, 0.3, 0.4][k]).abs() < tol,
            "{what}: max {b}"
        );
    }
}

#[test]
fn one_box_in_every_format_reads_the_same() {
    let o = [0.1, -0.05, 0.3];
    let (v, t) = cuboid(o);
    let cases: Vec<(&str, MeshFormat, Vec<u8>)> = vec![
        ("ascii stl", MeshFormat::Stl, ascii_stl(&v, &t).into_bytes()),
        ("binary stl", MeshFormat::Stl, binary_stl(&v, &t)),
        ("obj", MeshFormat::Obj, obj(&v, &t).into_bytes()),
        (
            "ascii ply (quads)",
            MeshFormat::Ply,
            ply_ascii(&v, &t).into_bytes(),
        ),
        ("binary ply le", MeshFormat::Ply, ply_binary(&v, &t, true)),
        ("binary ply be", MeshFormat::Ply, ply_binary(&v, &t, false)),
    ];
    for (what, format, bytes) in cases {
        let m = TriMesh::parse(&bytes, format).unwrap_or_else(|e| panic!("{what}: {e}"));
        assert_eq!(m.triangles().len(), 12, "{what}");
        assert_box(&m, o, what);
    }
    // Collada: millimetres and a node translation of (10, 20, 30) mm.
    let (v0, t0) = cuboid([0.0; 3]);
    let dae = collada_mm(&v0, &t0, [10.0, 20.0, 30.0]);
    let m = TriMesh::parse(dae.as_bytes(), MeshFormat::Collada).unwrap();
    assert_box(&m, [0.01, 0.02, 0.03], "collada");
}

#[test]
fn scale_and_mirror_keep_the_volume_positive() {
    let (v, t) = cuboid([0.0; 3]);
    let m = TriMesh::parse(&binary_stl(&v, &t), MeshFormat::Stl).unwrap();
    let scaled = m.clone().scaled(&Vector3::new(2.0, 1.0, 0.5));
    assert!((scaled.volume() - 0.024).abs() < 1e-6);
    let mirrored = m.scaled(&Vector3::new(-1.0, 1.0, 1.0));
    assert!(
        (mirrored.volume() - 0.024).abs() < 1e-6,
        "{}",
        mirrored.volume()
    );
}

#[test]
fn broken_files_are_errors() {
    let (v, t) = cuboid([0.0; 3]);
    let stl = ascii_stl(&v, &t);
    let cut = &stl[..stl.len() * 2 / 5];
    let e = TriMesh::parse(cut.as_bytes(), MeshFormat::Stl).unwrap_err();
    assert!(e.to_string().contains("truncated ASCII STL"), "{e}");
    let bin = binary_stl(&v, &t);
    let e = TriMesh::parse(&bin[..bin.len() - 7], MeshFormat::Stl).unwrap_err();
    assert!(e.to_string().contains("STL"), "{e}");
    assert!(TriMesh::parse(b"garbage", MeshFormat::Stl).is_err());
    // A face naming a vertex that does not exist.
    let bad = ply_ascii(&v, &t)
        .replace("4 ", "4 99 ")
        .replacen("99 ", "", 5);
    let e = TriMesh::parse(bad.as_bytes(), MeshFormat::Ply).unwrap_err();
    assert!(e.to_string().contains("vertex"), "{e}");
    // A truncated binary PLY.
    let ply = ply_binary(&v, &t, true);
    let e = TriMesh::parse(&ply[..ply.len() - 5], MeshFormat::Ply).unwrap_err();
    assert!(e.to_string().contains("truncated"), "{e}");
    // A face list without the vertices it needs.
    let e = TriMesh::parse(
        b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n\
          property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n\
          0 0 0\n2 0 0\n",
        MeshFormat::Ply,
    )
    .unwrap_err();
    assert!(e.to_string().contains("face 0 has 2 vertices"), "{e}");
    // OBJ with a non-finite vertex.
    let e = TriMesh::parse(b"v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", MeshFormat::Obj);
    assert!(e.is_err());
}

#[test]
fn files_are_named_in_errors_and_checked_before_reading() {
    let dir = std::env::temp_dir().join(format!("rotcal-mesh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let e = TriMesh::read(&dir.join("part.step"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("part.step") && e.contains("unknown mesh format"),
        "{e}"
    );
    let e = TriMesh::read(&dir.join("missing.stl"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing.stl"), "{e}");
    let folder = dir.join("folder.stl");
    std::fs::create_dir_all(&folder).unwrap();
    let e = TriMesh::read(&folder).unwrap_err().to_string();
    assert!(e.contains("not a regular file"), "{e}");
    let (v, t) = cuboid([0.0; 3]);
    let path = dir.join("BOX.OBJ");
    std::fs::write(&path, obj(&v, &t)).unwrap();
    assert_eq!(TriMesh::read(&path).unwrap().triangles().len(), 12);
    let cut = dir.join("cut.stl");
    let stl = ascii_stl(&v, &t);
    std::fs::write(&cut, &stl[..stl.len() / 2]).unwrap();
    let e = TriMesh::read(&cut).unwrap_err().to_string();
    assert!(e.contains("cut.stl") && e.contains("truncated"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_units_and_huge_counts_are_errors() {
    let (v, t) = cuboid([0.0; 3]);
    let dae = collada_mm(&v, &t, [0.0; 3]);
    for unit in ["-1", "nan", "inf", "0", "metre"] {
        let bad = dae.replace("meter=\"0.001\"", &format!("meter=\"{unit}\""));
        let e = TriMesh::parse(bad.as_bytes(), MeshFormat::Collada).unwrap_err();
        assert!(
            e.to_string().contains("not a positive number"),
            "{unit}: {e}"
        );
    }
    // A header announcing far more faces than the body holds is refused before allocating.
    let huge = ply_ascii(&v, &t).replace("element face 6", "element face 18446744073709551615");
    let e = TriMesh::parse(huge.as_bytes(), MeshFormat::Ply).unwrap_err();
    assert!(e.to_string().contains("limit"), "{e}");
    let many = ply_ascii(&v, &t).replace("element face 6", "element face 5000000");
    let e = TriMesh::parse(many.as_bytes(), MeshFormat::Ply).unwrap_err();
    assert!(e.to_string().contains("truncated"), "{e}");
    // A binary STL whose header announces more triangles than it holds.
    let mut bin = binary_stl(&v, &t);
    bin[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(TriMesh::parse(&bin, MeshFormat::Stl).is_err());
}
