//! Robot models: rotcal6 against the paper's D-H matrices, the D-H/URDF twins, URDF export,
//! and errors for bad descriptions.

mod common;

use std::path::PathBuf;

use nalgebra::Matrix4;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rotcal_core::model::dh::{DhConvention, DhRow, DhTable};
use rotcal_core::model::urdf::{load_urdf_file, load_urdf_str, MissingMeshPolicy, UrdfOptions};
use rotcal_core::{robots, CoreError, JointLimits, Robot};

/// rotcal6's modified D-H parameters (a_{i-1}, alpha_{i-1}, d_i, theta offset), written out
/// here independently of data/rotcal6.toml.
const ROTCAL6: [(f64, f64, f64, f64); 6] = [
    (0.0, 0.0, 0.400, 0.0),
    (0.150, -90.0, 0.0, -90.0),
    (0.450, 0.0, 0.0, 0.0),
    (0.035, -90.0, 0.420, 0.0),
    (0.0, 90.0, 0.0, 0.0),
    (0.0, -90.0, 0.080, 0.0),
];

/// Craig's modified D-H link matrix, element by element.
fn craig(a: f64, alpha: f64, d: f64, theta: f64) -> Matrix4<f64> {
    let (st, ct) = theta.sin_cos();
    let (sa, ca) = alpha.sin_cos();
    Matrix4::new(
        ct,
        -st,
        0.0,
        a,
        st * ca,
        ct * ca,
        -sa,
        -sa * d,
        st * sa,
        ct * sa,
        ca,
        ca * d,
        0.0,
        0.0,
        0.0,
        1.0,
    )
}

/// The paper's eq. (1), which is the standard D-H link matrix.
fn paper_eq1(a: f64, alpha: f64, d: f64, theta: f64) -> Matrix4<f64> {
    let (st, ct) = theta.sin_cos();
    let (sa, ca) = alpha.sin_cos();
    Matrix4::new(
        ct,
        -st * ca,
        st * sa,
        a * ct,
        st,
        ct * ca,
        -ct * sa,
        a * st,
        0.0,
        sa,
        ca,
        d,
        0.0,
        0.0,
        0.0,
        1.0,
    )
}

fn max_abs(m: &Matrix4<f64>) -> f64 {
    m.iter().fold(0.0, |a, v| a.max(v.abs()))
}

#[test]
fn rotcal6_fk_equals_product_of_craig_matrices() {
    let robot = robots::rotcal6();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for _ in 0..500 {
        let q = robot.random_configuration(&mut rng);
        let mut t = Matrix4::identity();
        for (i, (a, alpha, d, off)) in ROTCAL6.iter().enumerate() {
            t *= craig(*a, alpha.to_radians(), *d, q[i] + off.to_radians());
        }
        let fk = robot.fk(&q).unwrap().to_homogeneous();
        assert!(max_abs(&(fk - t)) < 1e-12);
    }
}

#[test]
fn standard_table_equals_product_of_paper_eq1() {
    // Eq. (1) of the paper is the standard D-H matrix; a standard table built from the same
    // numbers must reproduce the product of eq. (1) matrices.
    let rows: Vec<DhRow> = ROTCAL6
        .iter()
        .enumerate()
        .map(|(i, (a, alpha, d, off))| {
            DhRow::revolute(
                format!("j{i}"),
                *a,
                alpha.to_radians(),
                *d,
                off.to_radians(),
                JointLimits::unbounded(),
            )
        })
        .collect();
    let table = DhTable {
        name: "sdh".into(),
        convention: DhConvention::Standard,
        rows,
        base: nalgebra::Isometry3::identity(),
        tool: nalgebra::Isometry3::identity(),
        base_inertia: None,
        base_collision: Vec::new(),
    };
    let robot = table.to_robot().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for _ in 0..200 {
        let q = robot.random_configuration(&mut rng);
        let mut t = Matrix4::identity();
        for (i, (a, alpha, d, off)) in ROTCAL6.iter().enumerate() {
            t *= paper_eq1(*a, alpha.to_radians(), *d, q[i] + off.to_radians());
        }
        assert!(max_abs(&(robot.fk(&q).unwrap().to_homogeneous() - t)) < 1e-12);
    }
}

fn repo_data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../data")
        .join(name)
}

#[test]
fn rotcal6_urdf_twin_matches_dh_description() {
    let dh = robots::rotcal6();
    let urdf = Robot::from_urdf_file(repo_data("rotcal6.urdf"), &[]).unwrap();
    assert_eq!(dh.joint_names(), urdf.joint_names());
    assert_eq!(dh.position_limits(), urdf.position_limits());
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..200 {
        let q = dh.random_configuration(&mut rng);
        let a = dh.link_poses(&q).unwrap();
        let b = urdf.link_poses(&q).unwrap();
        for (f, pose) in dh.frames().iter().zip(&a) {
            let other = &b[urdf.frame_index(&f.name).unwrap()];
            assert!(
                max_abs(&(pose.to_homogeneous() - other.to_homogeneous())) < 1e-12,
                "{}",
                f.name
            );
        }
        assert!(
            max_abs(&(dh.fk(&q).unwrap().to_homogeneous() - urdf.fk(&q).unwrap().to_homogeneous()))
                < 1e-12
        );
    }
    // Same inertial parameters per moving body (expressed in each joint's frame).
    for (a, b) in dh.joints().iter().zip(urdf.joints()) {
        assert!((a.inertia.mass - b.inertia.mass).abs() < 1e-12);
        let ia = a.inertia.inertia_at_origin();
        let ib = b.inertia.inertia_at_origin();
        assert!((ia - ib).abs().max() < 1e-12, "{}", a.name);
    }
}

#[test]
fn shipped_urdf_is_what_the_exporter_writes() {
    let shipped = std::fs::read_to_string(repo_data("rotcal6.urdf")).unwrap();
    assert_eq!(
        shipped,
        robots::rotcal6().to_urdf_string(),
        "regenerate data/rotcal6.urdf (see data/rotcal6.toml)"
    );
}

#[test]
fn urdf_export_round_trip_kr16() {
    let Some((robot, _)) = common::reference_robot("kr16_2") else {
        return;
    };
    let text = robot.to_urdf_string();
    let options = UrdfOptions {
        missing_meshes: MissingMeshPolicy::Skip,
        tip: Some("tool0".into()),
        ..UrdfOptions::default()
    };
    let again = load_urdf_str(&text, "<export>", None, &options)
        .unwrap()
        .robot;
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for _ in 0..100 {
        let q = robot.random_configuration(&mut rng);
        // rpy text near gimbal lock (KR16's tool0 has pitch = 90°) costs a few 1e-12.
        let d = robot.fk(&q).unwrap().to_homogeneous() - again.fk(&q).unwrap().to_homogeneous();
        assert!(max_abs(&d) < 1e-10);
    }
}

#[test]
fn tool_and_base_transforms_apply() {
    let robot = robots::rotcal6();
    let tool = nalgebra::Isometry3::translation(0.0, 0.0, 0.12);
    let base = nalgebra::Isometry3::translation(1.0, 2.0, 0.5);
    let moved = robot.with_tool(tool).unwrap().with_base(base).unwrap();
    let q = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6];
    let expect = base * robot.fk(&q).unwrap() * tool;
    assert!(max_abs(&(moved.fk(&q).unwrap().to_homogeneous() - expect.to_homogeneous())) < 1e-12);
    let mut bad = tool;
    bad.translation.vector.z = f64::NAN;
    assert!(robot.with_tool(bad).is_err());
}

#[test]
fn batch_fk_equals_single_fk() {
    let robot = robots::rotcal6();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let qs: Vec<f64> = (0..50)
        .flat_map(|_| robot.random_configuration(&mut rng))
        .collect();
    let batch = robot.fk_batch(&qs).unwrap();
    for (row, pose) in qs.chunks(6).zip(&batch) {
        assert_eq!(*pose, robot.fk(row).unwrap());
    }
    assert!(robot.fk_batch(&qs[..7]).is_err());
    // Row-major homogeneous output, also for a batch large enough to be split over threads.
    let big: Vec<f64> = (0..5000)
        .flat_map(|_| robot.random_configuration(&mut rng))
        .collect();
    let mut flat = vec![0.0; 16 * 5000];
    robot.fk_batch_homogeneous_into(&big, &mut flat).unwrap();
    for (row, m) in big.chunks(6).zip(flat.chunks(16)) {
        let h = robot.fk(row).unwrap().to_homogeneous();
        for r in 0..4 {
            for c in 0..4 {
                assert!((h[(r, c)] - m[4 * r + c]).abs() < 1e-12);
            }
        }
    }
    assert!(robot
        .fk_batch_homogeneous_into(&big, &mut flat[..32])
        .is_err());
}

#[test]
fn jacobian_matches_finite_differences() {
    let robot = robots::rotcal6();
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    for _ in 0..20 {
        let q = robot.random_configuration(&mut rng);
        let j = robot
            .jacobian(&q, rotcal_core::JacobianFrame::World)
            .unwrap();
        let jl = robot
            .jacobian(&q, rotcal_core::JacobianFrame::Local)
            .unwrap();
        let t = robot.fk(&q).unwrap();
        let h = 1e-6;
        for k in 0..6 {
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[k] += h;
            qm[k] -= h;
            let (tp, tm) = (robot.fk(&qp).unwrap(), robot.fk(&qm).unwrap());
            let v = (tp.translation.vector - tm.translation.vector) / (2.0 * h);
            let w = rotcal_core::math::rotation_log(
                &(tp.rotation * tm.rotation.inverse()).to_rotation_matrix(),
            ) / (2.0 * h);
            for r in 0..3 {
                assert!((j[(r, k)] - v[r]).abs() < 1e-8);
                assert!((j[(r + 3, k)] - w[r]).abs() < 1e-8);
            }
            let lv = t.rotation.inverse() * v;
            for r in 0..3 {
                assert!((jl[(r, k)] - lv[r]).abs() < 1e-8);
            }
        }
        assert!(robot.manipulability(&q).unwrap() >= 0.0);
    }
}

fn urdf_error(text: &str) -> CoreError {
    load_urdf_str(text, "<test>", None, &UrdfOptions::default()).unwrap_err()
}

const TWO_LINKS: &str = r#"<robot name="r"><link name="a"/><link name="b"/>
<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
<limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#;

#[test]
fn bad_urdfs_are_named_errors() {
    assert!(load_urdf_str(TWO_LINKS, "<t>", None, &UrdfOptions::default()).is_ok());
    let e = urdf_error("<robot name='r'><link name='a'>");
    assert!(e.to_string().contains("malformed"), "{e}");
    let e = urdf_error(&TWO_LINKS.replace("revolute", "floating"));
    assert!(e.to_string().contains("unsupported type"), "{e}");
    let e = urdf_error(&TWO_LINKS.replace(r#"<child link="b"/>"#, r#"<child link="c"/>"#));
    assert!(e.to_string().contains("unknown link 'c'"), "{e}");
    let e = urdf_error(&TWO_LINKS.replace(r#"xyz="0 0 1""#, r#"xyz="0 0 0""#));
    assert!(e.to_string().contains("axis is zero"), "{e}");
    let e = urdf_error(&TWO_LINKS.replace(r#"lower="-1" upper="1""#, r#"lower="1" upper="-1""#));
    assert!(e.to_string().contains("exceeds upper"), "{e}");
    let looped = TWO_LINKS.replace(
        "</robot>",
        r#"<joint name="k" type="fixed"><parent link="b"/><child link="a"/></joint></robot>"#,
    );
    assert!(matches!(
        urdf_error(&looped),
        CoreError::KinematicLoop { .. }
    ));
    let two_roots = TWO_LINKS.replace("</robot>", r#"<link name="z"/></robot>"#);
    assert!(urdf_error(&two_roots).to_string().contains("2 root links"));
    let negative_mass = TWO_LINKS.replace(
        r#"<link name="b"/>"#,
        r#"<link name="b"><inertial><mass value="-1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>"#,
    );
    assert!(urdf_error(&negative_mass)
        .to_string()
        .contains("negative mass"));
    let missing = load_urdf_file("/nonexistent/robot.urdf", &UrdfOptions::default()).unwrap_err();
    assert!(missing.to_string().contains("cannot read"), "{missing}");
}

#[test]
fn missing_meshes_error_or_skip() {
    let text = TWO_LINKS.replace(
        r#"<link name="b"/>"#,
        r#"<link name="b"><collision><geometry><mesh filename="package://nope/m.stl"/></geometry></collision></link>"#,
    );
    let strict = UrdfOptions {
        missing_meshes: MissingMeshPolicy::Error,
        ..UrdfOptions::default()
    };
    match load_urdf_str(&text, "<t>", None, &strict) {
        Err(CoreError::MissingMesh { link, filename, .. }) => {
            assert_eq!(link, "b");
            assert_eq!(filename, "package://nope/m.stl");
        }
        other => panic!("{other:?}"),
    }
    let options = UrdfOptions {
        missing_meshes: MissingMeshPolicy::Skip,
        ..UrdfOptions::default()
    };
    let load = load_urdf_str(&text, "<t>", None, &options).unwrap();
    assert_eq!(
        load.skipped_meshes,
        vec!["b: package://nope/m.stl".to_string()]
    );
    assert!(load.robot.frames()[1].geometry.collision.is_empty());
}

#[test]
fn package_meshes_resolve_against_search_roots() {
    let Some(shared) = common::shared_dir() else {
        return;
    };
    let robots = shared.join("robots");
    let urdf = robots.join("kuka_kr16_support/urdf/kr16_2.urdf");
    // The shipped data has collision meshes but no visual ones.
    let options = UrdfOptions {
        package_dirs: vec![robots.clone()],
        missing_meshes: MissingMeshPolicy::Skip,
        tip: None,
        ..UrdfOptions::default()
    };
    let load = load_urdf_file(&urdf, &options).unwrap();
    assert!(
        load.skipped_meshes.iter().all(|m| m.contains("/visual/")),
        "{:?}",
        load.skipped_meshes
    );
    let robot = load.robot;
    let meshes: Vec<_> = robot
        .frames()
        .iter()
        .flat_map(|f| f.geometry.collision.iter())
        .filter_map(|g| match &g.shape {
            rotcal_core::model::Shape::Mesh { path, .. } => Some(path.clone()),
            _ => None,
        })
        .collect();
    assert!(!meshes.is_empty());
    assert!(meshes.iter().all(|p| p.is_file()));
}

#[test]
fn bad_joint_vectors_are_errors() {
    let robot = robots::rotcal6();
    assert!(matches!(
        robot.fk(&[0.0; 5]),
        Err(CoreError::WrongLength {
            expected: 6,
            got: 5,
            ..
        })
    ));
    assert!(matches!(
        robot.fk(&[0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0]),
        Err(CoreError::NonFinite { index: 2, .. })
    ));
    assert!(robot
        .jacobian(&[f64::INFINITY; 6], rotcal_core::JacobianFrame::World)
        .is_err());
}

#[test]
fn dh_toml_errors_name_the_line() {
    let bad = "name = \"x\"\nconvention = \"modified\"\n[[joints]]\nname = \"j1\"\nalpha_deg = \"ninety\"\n";
    let e = DhTable::from_toml_str(bad, "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("bad.toml") && e.contains("line 5"), "{e}");
    let both = "name = \"x\"\nconvention = \"modified\"\n[[joints]]\nname = \"j1\"\nalpha = 0.1\nalpha_deg = 3.0\n";
    let e = DhTable::from_toml_str(both, "both.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("not both"), "{e}");
    let unknown =
        "name = \"x\"\nconvention = \"modified\"\n[[joints]]\nname = \"j1\"\nalfa = 0.1\n";
    assert!(DhTable::from_toml_str(unknown, "u.toml")
        .unwrap_err()
        .to_string()
        .contains("alfa"));
}
