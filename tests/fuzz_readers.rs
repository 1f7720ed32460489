//! Property tests of the file readers on hostile input (issue 17): the URDF, D-H TOML, scene,
//! scenario, STL (ASCII and binary) and CSV readers are given a valid document mutated at
//! random (bytes replaced, inserted or deleted, tokens such as `nan`, `-1`, `1e400`, `<`, `]`
//! spliced in, truncation) and must return a value or an error, never panic. The CSV reader
//! is the command line's, driven through `rotcal calibrate tcp`, where a panic shows as exit
//! status 101. The inputs come from a fixed seed.

use proptest::prelude::*;
use rotcal::core::mesh::{MeshFormat, TriMesh};
use rotcal::core::model::dh::DhTable;
use rotcal::core::model::urdf::{load_urdf_str, UrdfOptions};
use rotcal::plan::collision::load_scene;
use rotcal::plan::scenario::Scenario;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// `cases` cases from a fixed seed (the same inputs every run), no failure files.
fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(17),
        ..ProptestConfig::default()
    }
}

fn data(path: &str) -> String {
    std::fs::read_to_string(format!("{ROOT}/data/{path}")).unwrap()
}

/// Pieces spliced into documents: numbers out of range, structure characters, keywords.
const TOKENS: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "-1",
    "0",
    "1e400",
    "-1e308",
    "18446744073709551616",
    "\"",
    "'",
    "[",
    "]",
    "{",
    "}",
    "<",
    ">",
    "/>",
    "</",
    "=",
    ",",
    "\n",
    "\r",
    "\u{feff}",
    "\0",
    "#",
    "::",
    "<joint",
    "<link",
    "<mimic joint=\"j\"/>",
    "[[obstacles]]",
    "kind = \"box\"",
    "facet normal",
    "vertex",
    "endloop",
    "solid",
    "x,y,z",
];

/// One edit: where (a fraction of the length), what (0 replace a byte, 1 insert a token,
/// 2 delete a run of bytes, 3 truncate), with which token / length.
fn edits() -> impl Strategy<Value = Vec<(f64, u8, usize)>> {
    prop::collection::vec((0.0..1.0f64, 0u8..4, 0usize..64), 1..6)
}

/// `seed` with the `edits` applied (byte-level, so that invalid UTF-8 can arise for the byte
/// readers; the text readers get it lossily decoded).
fn mutate(seed: &[u8], edits: &[(f64, u8, usize)]) -> Vec<u8> {
    let mut doc = seed.to_vec();
    for &(at, op, n) in edits {
        let i = ((doc.len() as f64) * at) as usize;
        let i = i.min(doc.len());
        match op {
            0 if i < doc.len() => doc[i] = (n as u8).wrapping_mul(37),
            1 => {
                let token = TOKENS[n % TOKENS.len()].as_bytes();
                doc.splice(i..i, token.iter().copied());
            }
            2 => {
                let end = (i + n).min(doc.len());
                doc.drain(i..end);
            }
            _ => doc.truncate(i),
        }
    }
    doc
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// A closed ASCII STL cube of 12 triangles.
fn ascii_stl() -> String {
    let v = |x: u8| f64::from(x & 1);
    let mut s = String::from("solid cube\n");
    let faces: [[u8; 3]; 12] = [
        [0, 1, 3],
        [0, 3, 2],
        [4, 6, 7],
        [4, 7, 5],
        [0, 4, 5],
        [0, 5, 1],
        [2, 3, 7],
        [2, 7, 6],
        [0, 2, 6],
        [0, 6, 4],
        [1, 5, 7],
        [1, 7, 3],
    ];
    for f in faces {
        s.push_str("facet normal 0 0 0\nouter loop\n");
        for c in f {
            s.push_str(&format!("vertex {} {} {}\n", v(c), v(c >> 1), v(c >> 2)));
        }
        s.push_str("endloop\nendfacet\n");
    }
    s + "endsolid cube\n"
}

/// The same cube as binary STL.
fn binary_stl() -> Vec<u8> {
    let mesh = TriMesh::parse(ascii_stl().as_bytes(), MeshFormat::Stl).unwrap();
    let mut out = vec![0u8; 80];
    out.extend_from_slice(&(mesh.triangles().len() as u32).to_le_bytes());
    for t in mesh.triangles() {
        out.extend_from_slice(&[0u8; 12]);
        for &i in t {
            for c in mesh.vertices()[i as usize].iter() {
                out.extend_from_slice(&(*c as f32).to_le_bytes());
            }
        }
        out.extend_from_slice(&[0u8; 2]);
    }
    out
}

proptest! {
    #![proptest_config(config(400))]

    #[test]
    fn the_urdf_reader_never_panics(e in edits()) {
        let doc = text(&mutate(data("rotcal6.urdf").as_bytes(), &e));
        let _ = load_urdf_str(&doc, "fuzz.urdf", None, &UrdfOptions::default());
    }

    #[test]
    fn the_dh_toml_reader_never_panics(e in edits()) {
        let doc = text(&mutate(data("rotcal6.toml").as_bytes(), &e));
        if let Ok(table) = DhTable::from_toml_str(&doc, "fuzz.toml") {
            let _ = table.to_robot();
        }
    }

    #[test]
    fn the_scenario_reader_never_panics(e in edits(), three in any::<bool>()) {
        let seed = data(if three { "scenarios/paper_3d.toml" } else { "scenarios/paper_2d.toml" });
        let doc = text(&mutate(seed.as_bytes(), &e));
        if let Ok(s) = Scenario::from_toml_str(&doc, "fuzz.toml") {
            let _ = if three { s.map3().map(|_| ()) } else { s.map2().map(|_| ()) };
        }
    }

    #[test]
    fn the_stl_reader_never_panics(e in edits(), binary in any::<bool>()) {
        let seed = if binary { binary_stl() } else { ascii_stl().into_bytes() };
        let _ = TriMesh::parse(&mutate(&seed, &e), MeshFormat::Stl);
    }
}

proptest! {
    // The scene reader takes a path: each case writes a file.
    #![proptest_config(config(200))]

    #[test]
    fn the_scene_reader_never_panics(e in edits()) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("scene.toml");
        std::fs::write(&path, mutate(data("scenes/three_workstations.toml").as_bytes(), &e)).unwrap();
        let _ = load_scene(&path);
    }
}

proptest! {
    // The CSV reader runs in the `rotcal` binary: a process per case.
    #![proptest_config(config(48))]

    #[test]
    fn the_csv_reader_never_panics(e in edits()) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("tcp.csv");
        std::fs::write(&path, mutate(data("examples/tcp.csv").as_bytes(), &e)).unwrap();
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_rotcal"))
            .args(["calibrate", "tcp"])
            .arg(&path)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        prop_assert!(matches!(out.status.code(), Some(0 | 1)), "{:?}: {}", out.status, stderr);
        prop_assert!(!stderr.contains("panicked"), "{}", stderr);
    }
}
