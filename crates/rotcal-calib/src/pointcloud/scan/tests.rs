//! Round trips of every format, units, dropped points, and hostile input.

use nalgebra::{Point3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::*;

/// Positions and colours exactly, normals to float32 rounding (readers normalise them again,
/// PCD stores float32).
fn assert_same(a: &Scan, b: &Scan, what: &str) {
    assert_eq!(a.cloud.points(), b.cloud.points(), "{what}");
    assert_eq!(a.colors, b.colors, "{what}");
    assert_eq!(a.dropped, b.dropped, "{what}");
    match (a.cloud.normals(), b.cloud.normals()) {
        (None, None) => {}
        (Some(x), Some(y)) => {
            assert!(
                x.iter().zip(y).all(|(u, v)| (u - v).norm() < 1e-6),
                "{what}"
            )
        }
        _ => panic!("{what}: normals present on one side only"),
    }
}

fn sample(n: usize, normals: bool, colors: bool) -> Scan {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let pts: Vec<Point3<f64>> = (0..n)
        .map(|_| {
            // float32-representable, so the float32 PCD files hold them exactly.
            let mut f = |off: f32| f64::from(rng.random::<f32>() + off);
            Point3::new(f(0.0), f(-0.5), f(1.0))
        })
        .collect();
    let mut cloud = PointCloud::new(pts).unwrap();
    if normals {
        let ns = (0..n)
            .map(|_| Vector3::new(rng.random::<f64>() - 0.5, rng.random(), 0.3).normalize())
            .collect();
        cloud.set_normals(ns).unwrap();
    }
    let colors = colors.then(|| {
        (0..n)
            .map(|_| [rng.random(), rng.random(), rng.random()])
            .collect()
    });
    Scan {
        cloud,
        colors,
        dropped: 0,
    }
}

const ALL: [ScanFormat; 5] = [
    ScanFormat::PlyAscii,
    ScanFormat::PlyBinary,
    ScanFormat::PcdAscii,
    ScanFormat::PcdBinary,
    ScanFormat::PcdBinaryCompressed,
];

#[test]
fn every_format_round_trips_exactly() {
    for (normals, colors) in [(false, false), (true, false), (false, true), (true, true)] {
        let s = sample(300, normals, colors);
        for f in ALL {
            let bytes = encode_scan(&s, f, LengthUnit::Metre).unwrap();
            let back = parse_scan(&bytes, LengthUnit::Metre).unwrap();
            assert_same(
                &back,
                &s,
                &format!("{f:?} normals {normals} colours {colors}"),
            );
        }
    }
    let empty = Scan::default();
    for f in ALL {
        let bytes = encode_scan(&empty, f, LengthUnit::Metre).unwrap();
        assert_same(
            &parse_scan(&bytes, LengthUnit::Metre).unwrap(),
            &empty,
            "empty",
        );
    }
}

#[test]
fn millimetre_files_are_scaled() {
    let s = sample(50, true, false);
    let bytes = encode_scan(&s, ScanFormat::PlyBinary, LengthUnit::Millimetre).unwrap();
    let as_m = parse_scan(&bytes, LengthUnit::Metre).unwrap();
    for (a, b) in as_m.cloud.points().iter().zip(s.cloud.points()) {
        assert!((a - b * 1e3).norm() < 1e-9);
    }
    let back = parse_scan(&bytes, LengthUnit::Millimetre).unwrap();
    for (a, b) in back.cloud.points().iter().zip(s.cloud.points()) {
        assert!((a - b).norm() < 1e-15);
    }
    assert!(LengthUnit::parse("inch").is_err());
}

#[test]
fn foreign_headers_are_read() {
    // Float colours, a face list after the vertices, CR LF line ends, an organised cloud
    // with a NaN point, an unsigned packed rgba.
    let ply = b"ply\r\nformat ascii 1.0\r\ncomment x\r\nelement vertex 2\r\nproperty float x\r\n\
property float y\r\nproperty float z\r\nproperty float red\r\nproperty float green\r\n\
property float blue\r\nelement face 1\r\nproperty list uchar int vertex_indices\r\nend_header\r\n\
1 2 3 1 0 0.5\r\n4 5 6 0 1 0\r\n3 0 1 1\r\n";
    let s = parse_scan(ply, LengthUnit::Metre).unwrap();
    assert_eq!(s.cloud.points()[1], Point3::new(4.0, 5.0, 6.0));
    assert_eq!(s.colors.unwrap(), vec![[255, 0, 128], [0, 255, 0]]);
    let pcd = b"VERSION .7\nFIELDS x y z rgba\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\n\
WIDTH 2\nHEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\nDATA ascii\n1 2 3 16711680\nnan nan nan 0\n\
0.5 0.25 1 255\n7 8 9 65280\n";
    let s = parse_scan(pcd, LengthUnit::Metre).unwrap();
    assert_eq!(s.dropped, 1);
    assert_eq!(s.cloud.len(), 3);
    assert_eq!(
        s.colors.unwrap(),
        vec![[255, 0, 0], [0, 0, 255], [0, 255, 0]]
    );
}

#[test]
fn truncated_and_malformed_files_are_errors() {
    let s = sample(40, true, true);
    for f in ALL {
        let bytes = encode_scan(&s, f, LengthUnit::Metre).unwrap();
        let cut = &bytes[..bytes.len() * 3 / 4];
        let e = parse_scan(cut, LengthUnit::Metre).unwrap_err().to_string();
        assert!(
            e.contains("truncated") || e.contains("LZF") || e.contains("short"),
            "{f:?}: {e}"
        );
    }
    for bad in [
        &b""[..],
        b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n",
        b"ply\nformat binary_little_endian 1.0\nelement vertex 99999999999\nproperty float x\nproperty float y\nproperty float z\nend_header\n",
        b"FIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nDATA binary\n",
        b"FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nDATA lzma\n",
    ] {
        assert!(parse_scan(bad, LengthUnit::Metre).is_err());
    }
    let dir = std::env::temp_dir();
    assert!(read_scan(&dir, LengthUnit::Metre)
        .unwrap_err()
        .to_string()
        .contains("not a regular file"));
    assert!(ScanFormat::from_path(Path::new("a.xyz"), "binary").is_err());
    assert!(ScanFormat::from_path(Path::new("a.ply"), "binary_compressed").is_err());
    assert_eq!(
        ScanFormat::from_path(Path::new("a.PCD"), "binary_compressed").unwrap(),
        ScanFormat::PcdBinaryCompressed
    );
}

#[test]
fn mutated_files_never_panic() {
    // A small seeded fuzz: random byte flips, insertions and truncations of valid files
    // must give a scan or an error, never a panic or an over-allocation.
    let s = sample(30, true, true);
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for f in ALL {
        let good = encode_scan(&s, f, LengthUnit::Metre).unwrap();
        for _ in 0..400 {
            let mut b = good.clone();
            for _ in 0..rng.random_range(1..6) {
                let i = rng.random_range(0..b.len());
                match rng.random_range(0..3) {
                    0 => b[i] = rng.random(),
                    1 => b.insert(i, rng.random_range(b'0'..=b'9')),
                    _ => b.truncate(i.max(1)),
                }
            }
            let _ = parse_scan(&b, LengthUnit::Metre);
        }
    }
}
