//! Part symmetries found at training: the groups of procedural parts, every reported
//! motion checked against the mesh itself, and their use in the pose result.

use std::path::PathBuf;

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use rotcal_calib::pointcloud::registration::{PipelineOptions, TemplateOptions};
use rotcal_calib::pointcloud::scene::{render, resting_pose, tilted_camera_pose};
use rotcal_calib::pointcloud::scene::{SceneObject, SceneSpec};
use rotcal_calib::pointcloud::symmetry::Symmetry;
use rotcal_calib::pointcloud::{estimate_pose, Template, TriangleMesh};
use rotcal_core::math::pose_distance;

fn template(mesh: &TriangleMesh) -> Template {
    Template::from_mesh(mesh, &TemplateOptions::for_part(mesh.vertices()).unwrap()).unwrap()
}

/// The largest distance from `motion` applied to (up to 400 of) the mesh's vertices to the
/// mesh's surface, by brute force over its triangles.
fn surface_gap(mesh: &TriangleMesh, motion: &Isometry3<f64>) -> f64 {
    let step = (mesh.vertices().len() / 400).max(1);
    mesh.vertices()
        .iter()
        .step_by(step)
        .map(|v| {
            let p = motion * v;
            (0..mesh.triangles().len())
                .map(|t| (mesh.closest_point_on_triangle(t, &p) - p).norm())
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
}

/// Every motion `symmetry` reports maps `mesh` onto itself within `tolerance`, and so do
/// turns by arbitrary angles about its continuous axis.
fn assert_sound(name: &str, mesh: &TriangleMesh, symmetry: &Symmetry, tolerance: f64) {
    let mut motions = symmetry.elements.clone();
    if let Some((point, dir)) = symmetry.axis {
        for angle in [0.4_f64, 1.3, 2.9, 4.4] {
            let rot = UnitQuaternion::from_axis_angle(&Unit::new_normalize(dir), angle);
            motions.push(Isometry3::from_parts(
                Translation3::from(point.coords - rot * point.coords),
                rot,
            ));
        }
    }
    for g in &motions {
        let gap = surface_gap(mesh, g);
        assert!(
            gap <= tolerance,
            "{name}: {g:?} leaves a vertex {gap:e} m off the surface"
        );
    }
}

#[test]
fn procedural_parts_have_their_rotation_groups() {
    // (part, listed elements, continuous axis)
    let cases = [
        (
            "box",
            TriangleMesh::cuboid(Vector3::new(0.1, 0.06, 0.03)),
            3,
            false,
        ),
        (
            "square bar",
            TriangleMesh::cuboid(Vector3::new(0.1, 0.05, 0.05)),
            7,
            false,
        ),
        (
            "cube",
            TriangleMesh::cuboid(Vector3::new(0.05, 0.05, 0.05)),
            23,
            false,
        ),
        (
            "hexagonal prism",
            TriangleMesh::cylinder(0.03, 0.05, 6),
            11,
            false,
        ),
        ("disc", TriangleMesh::cylinder(0.05, 0.02, 64), 1, true),
        (
            "L bracket",
            TriangleMesh::l_bracket(0.08, 0.05, 0.04, 0.005),
            0,
            false,
        ),
    ];
    for (name, mesh, elements, continuous) in cases {
        let mesh = mesh.unwrap();
        let tpl = template(&mesh);
        let s = tpl.symmetry();
        assert_eq!(s.elements.len(), elements, "{name}: {s:?}");
        assert_eq!(s.axis.is_some(), continuous, "{name}: {s:?}");
        // A 64-gon turned by an arbitrary angle leaves its corners 0.06 mm inside.
        assert_sound(name, &mesh, s, 0.2e-3);
        // Saved templates keep them (they are found again from the same samples).
        let loaded = Template::from_bytes(&tpl.to_bytes()).unwrap();
        assert_eq!(loaded.symmetry(), s, "{name}");
    }
}

#[test]
fn a_part_moved_off_the_origin_keeps_its_symmetry() {
    let pose = Isometry3::new(Vector3::new(0.3, -0.2, 0.1), Vector3::new(0.3, 0.7, -0.2));
    let mesh = TriangleMesh::cylinder(0.03, 0.05, 6)
        .unwrap()
        .transformed(&pose);
    let s = template(&mesh).symmetry().clone();
    assert_eq!(s.elements.len(), 11);
    assert_sound("moved prism", &mesh, &s, 0.2e-3);
}

#[test]
fn real_links_report_only_true_symmetries() {
    let dir = std::env::var_os("ROTCAL_SHARED_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"))
        .join("robots");
    if !dir.is_dir() {
        eprintln!("skipping: ../shared/robots is absent");
        return;
    }
    let links = [
        "kuka_kr16_support/meshes/kr16_2/collision/link_2.stl",
        "kuka_kr16_support/meshes/kr16_2/collision/link_6.stl",
        "example-robot-data/robots/ur_description/meshes/ur5/collision/upperarm.stl",
        "example-robot-data/robots/ur_description/meshes/ur5/collision/wrist1.stl",
        "example-robot-data/robots/panda_description/meshes/collision/link4.stl",
    ];
    for rel in links {
        let mesh = TriangleMesh::read(&dir.join(rel)).unwrap();
        let s = template(&mesh).symmetry().clone();
        let size = rotcal_calib::pointcloud::template::extent(mesh.vertices()).unwrap();
        assert_sound(rel, &mesh, &s, 0.005 * size);
    }
}

#[test]
fn the_pose_lists_its_equivalents_and_names_a_symmetric_rival() {
    let mesh = TriangleMesh::cuboid(Vector3::new(0.08, 0.06, 0.03)).unwrap();
    let tpl = template(&mesh);
    let camera = rotcal_calib::pointcloud::experiments::table2_camera().unwrap();
    let rot = nalgebra::Rotation3::from_euler_angles(0.0, 0.0, 0.4);
    let truth_world = resting_pose(&mesh, rot, 0.01, -0.005);
    let camera_pose = tilted_camera_pose(0.5, 0.3);
    let spec = SceneSpec {
        camera,
        camera_pose,
        table: Some([0.5, 0.5]),
        objects: vec![SceneObject {
            mesh: mesh.clone(),
            pose: truth_world,
        }],
        depth_noise: 0.3e-3,
        dropout: 0.0,
        seed: 3,
    };
    let cloud = render(&spec).unwrap().cloud;
    let truth = camera_pose.inverse() * truth_world;
    let reg = estimate_pose(&cloud, &tpl, &PipelineOptions::for_template(&tpl)).unwrap();
    assert!(reg.success);
    assert_eq!(reg.equivalent_poses.len(), 3);
    assert!(reg.symmetry_axis.is_none());
    // The truth is the reported pose or one of its equivalents.
    let error = |p: &Isometry3<f64>| pose_distance(p, &truth);
    let best = std::iter::once(&reg.pose)
        .chain(&reg.equivalent_poses)
        .map(error)
        .fold((f64::INFINITY, f64::INFINITY), |a, b| {
            if b.1 < a.1 {
                b
            } else {
                a
            }
        });
    assert!(best.0 < 1e-3 && best.1 < 1f64.to_radians(), "{best:?}");
    if let Some(a) = reg.ambiguity {
        assert!(a.symmetric, "{a:?}");
    }
}
