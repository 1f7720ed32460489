//! Point-cloud pipeline on synthetic depth scenes with known ground truth.

use nalgebra::{Isometry3, Point3, Rotation3, Vector3};
use rotcal_calib::camera::Camera;
use rotcal_calib::pointcloud::experiments::{table2_camera, table2_part, TABLE2_TILT_DEG};
use rotcal_calib::pointcloud::icp::{icp_point_to_plane, IcpOptions};
use rotcal_calib::pointcloud::registration::{Coarse, PipelineOptions, TemplateOptions, Views};
use rotcal_calib::pointcloud::scene::{
    render, resting_pose, tilted_camera_pose, SceneObject, SceneSpec,
};
use rotcal_calib::pointcloud::{estimate_pose, PointCloud, Template, TriangleMesh};
use rotcal_core::math::pose_distance;

const TILT: f64 = TABLE2_TILT_DEG * std::f64::consts::PI / 180.0;

fn camera() -> Camera {
    table2_camera().unwrap()
}

fn part() -> TriangleMesh {
    table2_part().unwrap()
}

/// The scene, the true camera ← object pose.
fn scene(
    mesh: &TriangleMesh,
    yaw: f64,
    tilt: f64,
    noise: f64,
    seed: u64,
) -> (PointCloud, Isometry3<f64>, Vec<Point3<f64>>) {
    let rot = Rotation3::from_euler_angles(tilt, 0.0, yaw);
    let pose = resting_pose(mesh, rot, 0.01, -0.005);
    let spec = SceneSpec {
        camera: camera(),
        camera_pose: tilted_camera_pose(0.5, TILT),
        table: Some([0.5, 0.5]),
        objects: vec![SceneObject {
            mesh: mesh.clone(),
            pose,
        }],
        depth_noise: noise,
        dropout: 0.0,
        seed,
    };
    let r = render(&spec).unwrap();
    let obj = r.points_of(1);
    (r.cloud, spec.camera_pose.inverse() * pose, obj)
}

#[test]
fn noise_free_registration_is_exact() {
    let mesh = part();
    let tpl =
        Template::from_mesh(&mesh, &TemplateOptions::for_camera(camera(), 0.5, TILT)).unwrap();
    for (k, yaw) in [0.3, 1.7].into_iter().enumerate() {
        let (cloud, truth, obj) = scene(&mesh, yaw, 0.0, 0.0, k as u64);
        let t0 = std::time::Instant::now();
        let reg = estimate_pose(&cloud, &tpl, &PipelineOptions::default()).unwrap();
        eprintln!("time {:?}", t0.elapsed());
        let (dp, dr) = pose_distance(&reg.pose, &truth);
        eprintln!(
            "yaw {yaw}: pipeline dp {dp:e} dr {dr:e} fit {} amb {:?}",
            reg.fitness,
            reg.ambiguity.is_some()
        );
        let fine = icp_point_to_plane(
            &obj,
            tpl.target(),
            &reg.pose.inverse(),
            &IcpOptions {
                tolerance: 1e-12,
                max_iterations: 50,
                ..Default::default()
            },
        )
        .unwrap();
        let (dp, dr) = pose_distance(&fine.pose.inverse(), &truth);
        eprintln!(
            "  exact: dp {dp:e} dr {dr:e} it {} conv {} rmse {:e} fit {}",
            fine.iterations, fine.converged, fine.inlier_rmse, fine.fitness
        );
        assert!(dp < 1e-6 && dr < 1e-6, "dp {dp}, dr {dr}");
    }
}

#[test]
fn noisy_registration_within_bounds() {
    let mesh = part();
    let tpl =
        Template::from_mesh(&mesh, &TemplateOptions::for_camera(camera(), 0.5, TILT)).unwrap();
    for (k, yaw) in [0.5, -1.2, 2.2].into_iter().enumerate() {
        let (cloud, truth, _) = scene(&mesh, yaw, 0.0, 0.3e-3, 10 + k as u64);
        let reg = estimate_pose(&cloud, &tpl, &PipelineOptions::default()).unwrap();
        let (dp, dr) = pose_distance(&reg.pose, &truth);
        eprintln!(
            "noisy yaw {yaw}: {:.4} mm {:.4} deg",
            dp * 1e3,
            dr.to_degrees()
        );
        assert!(
            dp <= 0.1e-3 && dr.to_degrees() <= 0.1,
            "yaw {yaw}: dp {dp}, dr {dr}"
        );
    }
}

#[test]
fn symmetric_part_raises_the_ambiguity_warning() {
    let mesh = TriangleMesh::cuboid(Vector3::new(0.08, 0.06, 0.03)).unwrap();
    let tpl =
        Template::from_mesh(&mesh, &TemplateOptions::for_camera(camera(), 0.5, TILT)).unwrap();
    let (cloud, _, _) = scene(&mesh, 0.4, 0.0, 0.0, 3);
    let reg = estimate_pose(&cloud, &tpl, &PipelineOptions::default()).unwrap();
    let amb = reg.ambiguity.expect("a plain box has symmetric poses");
    assert!(amb.angle > 5f64.to_radians());
}

#[test]
fn bad_input_is_an_error() {
    use rotcal_calib::pointcloud::normals::{estimate_normals, NormalOrientation};
    use rotcal_calib::pointcloud::plane::{segment_plane, PlaneOptions};
    let mesh = part();
    let tpl =
        Template::from_mesh(&mesh, &TemplateOptions::for_camera(camera(), 0.5, TILT)).unwrap();
    let empty = PointCloud::new(vec![]).unwrap();
    assert!(estimate_pose(&empty, &tpl, &PipelineOptions::default()).is_err());
    assert!(PointCloud::new(vec![Point3::new(0.0, f64::NAN, 0.0)]).is_err());
    let few = PointCloud::new(vec![Point3::origin(), Point3::new(1.0, 0.0, 0.0)]).unwrap();
    assert!(segment_plane(&few, &PlaneOptions::default()).is_err());
    let five = PointCloud::new(
        (0..5)
            .map(|i| Point3::new(i as f64, (i * i) as f64, 0.0))
            .collect(),
    )
    .unwrap();
    assert!(estimate_normals(&five, 10, NormalOrientation::Viewpoint(Point3::origin())).is_err());
    assert!(TriangleMesh::from_stl_bytes(b"garbage").is_err());
}

/// Whole-sphere training sized by the part: the part resting on its side or upright is found
/// (within 0.2 mm / 0.2 deg at 0.3 mm noise), passes the self-check, and the refined rivals
/// (flips, 90° turns) rank below it.
#[test]
fn part_sized_template_finds_a_part_on_any_face() {
    let mesh = part();
    let tpl =
        Template::from_mesh(&mesh, &TemplateOptions::for_part(mesh.vertices()).unwrap()).unwrap();
    let options = PipelineOptions::for_template(&tpl);
    let half_pi = std::f64::consts::FRAC_PI_2;
    for (k, (roll, yaw)) in [(-half_pi, 0.4), (half_pi, 2.0), (0.0, 1.0)]
        .into_iter()
        .enumerate()
    {
        let (cloud, truth, _) = scene(&mesh, yaw, roll, 0.3e-3, 20 + k as u64);
        let reg = estimate_pose(&cloud, &tpl, &options).unwrap();
        let (dp, dr) = pose_distance(&reg.pose, &truth);
        assert!(
            dp < 0.2e-3 && dr.to_degrees() < 0.2,
            "roll {roll}: {dp} m, {dr} rad"
        );
        assert!(reg.success, "{:?}", reg.visibility);
        let best = reg.hypotheses[0].rank;
        for h in &reg.hypotheses[1..] {
            let (_, r) = pose_distance(&h.pose, &truth);
            if r.to_degrees() > 5.0 {
                assert!(
                    h.rank < best,
                    "a rival ranks {} against {best}: {:?}",
                    h.rank,
                    h.visibility
                );
            }
        }
    }
}

/// A template of a part that is not in the scene: the pipeline answers, with success false.
#[test]
fn absent_part_is_not_found() {
    let present = part();
    let absent = TriangleMesh::l_bracket(0.07, 0.05, 0.04, 0.006).unwrap();
    let tpl = Template::from_mesh(
        &absent,
        &TemplateOptions::for_part(absent.vertices()).unwrap(),
    )
    .unwrap();
    let (cloud, _, _) = scene(&present, 0.7, 0.0, 0.3e-3, 31);
    let reg = estimate_pose(&cloud, &tpl, &PipelineOptions::for_template(&tpl)).unwrap();
    assert!(!reg.success, "{:?}", reg.visibility);
}

/// The default cascade: when point-pair voting's result passes the self-check, SAC-IA does not
/// run (no scene features) and the answer is voting's alone; when it fails (the part is not
/// in the scene), SAC-IA's hypotheses join the refinement.
#[test]
fn the_cascade_runs_sac_ia_only_when_voting_fails() {
    let mesh = part();
    let tpl =
        Template::from_mesh(&mesh, &TemplateOptions::for_part(mesh.vertices()).unwrap()).unwrap();
    let cascade = PipelineOptions::for_template(&tpl);
    assert_eq!(cascade.coarse, Coarse::Cascade);
    let voting = PipelineOptions {
        coarse: Coarse::Ppf,
        ..cascade
    };
    let (cloud, _, _) = scene(&mesh, 1.0, 0.0, 0.3e-3, 22);
    let reg = estimate_pose(&cloud, &tpl, &cascade).unwrap();
    assert!(reg.success);
    assert!(reg.scene_features.1.is_empty() && reg.times.features == 0.0);
    let voted = estimate_pose(&cloud, &tpl, &voting).unwrap();
    assert_eq!(
        (reg.pose, reg.hypotheses.len()),
        (voted.pose, voted.hypotheses.len())
    );

    let absent = TriangleMesh::l_bracket(0.07, 0.05, 0.04, 0.006).unwrap();
    let other = Template::from_mesh(
        &absent,
        &TemplateOptions::for_part(absent.vertices()).unwrap(),
    )
    .unwrap();
    let cascade = PipelineOptions::for_template(&other);
    let voting = PipelineOptions {
        coarse: Coarse::Ppf,
        ..cascade
    };
    let miss = estimate_pose(&cloud, &other, &cascade).unwrap();
    let voted = estimate_pose(&cloud, &other, &voting).unwrap();
    assert!(!miss.success && !voted.success);
    assert!(!miss.scene_features.1.is_empty() && miss.times.features > 0.0);
    assert!(miss.hypotheses.len() > voted.hypotheses.len());
}

/// A scene in mm with a template in m (and the reverse) is an error that names the units.
#[test]
fn mismatched_units_are_an_error() {
    let mesh = part();
    let tpl =
        Template::from_mesh(&mesh, &TemplateOptions::for_part(mesh.vertices()).unwrap()).unwrap();
    let (cloud, _, _) = scene(&mesh, 0.7, 0.0, 0.3e-3, 32);
    let mm = PointCloud::new(cloud.points().iter().map(|p| p * 1e3).collect()).unwrap();
    let e = estimate_pose(&mm, &tpl, &PipelineOptions::for_template(&tpl)).unwrap_err();
    assert!(e.to_string().contains("unit"), "{e}");
    let big = mesh.transformed(&Isometry3::identity());
    let big = TriangleMesh::new(
        big.vertices().iter().map(|p| p * 1e3).collect(),
        big.triangles().to_vec(),
    )
    .unwrap();
    let tpl_mm =
        Template::from_mesh(&big, &TemplateOptions::for_part(big.vertices()).unwrap()).unwrap();
    let e = estimate_pose(&cloud, &tpl_mm, &PipelineOptions::for_template(&tpl_mm)).unwrap_err();
    assert!(e.to_string().contains("unit"), "{e}");
}

/// A sphere-view cell far too small for the part (lengths in metres for a part in
/// millimetres) is refused before any training, naming the cell; a NaN, infinite, zero or
/// negative cell and zero views are refused as settings.
#[test]
fn view_cell_too_small_for_the_part_is_an_error() {
    let mesh = part();
    let mut options = TemplateOptions::for_part(mesh.vertices()).unwrap();
    options.views = Views::Sphere {
        count: 8,
        cell: 1e-9,
    };
    let e = Template::from_mesh(&mesh, &options).unwrap_err();
    assert!(e.to_string().contains("view cell"), "{e}");
    for (count, cell) in [
        (8, f64::NAN),
        (8, f64::INFINITY),
        (8, 0.0),
        (8, -1e-3),
        (0, 1e-3),
    ] {
        options.views = Views::Sphere { count, cell };
        let e = Template::from_mesh(&mesh, &options).unwrap_err();
        assert!(
            e.to_string().contains("at least one view"),
            "{count} {cell}: {e}"
        );
    }
}

/// A saved and loaded template gives the same pose as the original; corrupt files are errors.
#[test]
fn template_save_load_round_trip() {
    let mesh = part();
    let tpl =
        Template::from_mesh(&mesh, &TemplateOptions::for_part(mesh.vertices()).unwrap()).unwrap();
    let bytes = tpl.to_bytes();
    let back = Template::from_bytes(&bytes).unwrap();
    assert_eq!(back.to_bytes().len(), bytes.len());
    let (cloud, _, _) = scene(&mesh, 0.9, 0.0, 0.3e-3, 41);
    let options = PipelineOptions::for_template(&tpl);
    let a = estimate_pose(&cloud, &tpl, &options).unwrap();
    let b = estimate_pose(&cloud, &back, &options).unwrap();
    let (dp, dr) = pose_distance(&a.pose, &b.pose);
    assert!(dp < 1e-9 && dr < 1e-9, "{dp} {dr}");
    for cut in [3, 100, bytes.len() / 2, bytes.len() - 1] {
        assert!(Template::from_bytes(&bytes[..cut]).is_err());
    }
    assert!(Template::from_bytes(b"RTPL\x09\0\0\0").is_err());
    // The point-pair settings close the file: a flag byte, then the step ratio, angle bins,
    // stride, count (u64) and cluster sizes. A bad flag, a NaN, huge or negative step ratio
    // and an absurd bin count are errors, never a huge table.
    let tail = bytes.len() - 49;
    let with = |at: usize, patch: &[u8]| {
        let mut b = bytes.clone();
        b[at..at + patch.len()].copy_from_slice(patch);
        Template::from_bytes(&b)
    };
    assert!(with(tail, &[7]).is_err());
    for bad in [f64::NAN, f64::INFINITY, 1e300, -0.05, 0.0] {
        let e = with(tail + 1, &bad.to_le_bytes()).unwrap_err();
        assert!(e.to_string().contains("point-pair"), "{bad}: {e}");
    }
    assert!(with(tail + 9, &u64::MAX.to_le_bytes()).is_err());
    assert!(with(tail + 17, &0u64.to_le_bytes()).is_err());
}

#[test]
fn a_part_in_millimetres_is_refused_before_anything_is_allocated() {
    // The Table-2 box given in millimetres with metre-sized feature lengths: its occupancy
    // grid at the 1.5 mm score cell would be 4e13 cells (42 TB).
    let mm =
        TriangleMesh::box_with_bore(Vector3::new(80.0, 60.0, 30.0), [18.0, 10.0], 10.0, 20.0, 32)
            .unwrap();
    let e = Template::from_mesh(&mm, &TemplateOptions::for_camera(camera(), 0.5, TILT))
        .expect_err("a 100 m part at a 1.5 mm cell is refused");
    let msg = e.to_string();
    assert!(
        msg.contains("cells") && msg.contains("millimetres"),
        "{msg}"
    );
    // Sized by the part it trains (every length scales with it).
    Template::from_mesh(&mm, &TemplateOptions::for_part(mm.vertices()).unwrap()).unwrap();
}

/// A table so large that its far corners pass behind the camera is clipped at the near
/// plane, not dropped: it fills the view below the horizon.
#[test]
fn a_table_reaching_behind_the_camera_is_rendered() {
    let cam = camera();
    let spec = SceneSpec {
        camera: cam,
        camera_pose: tilted_camera_pose(0.5, TILT),
        table: Some([5.0, 5.0]),
        objects: vec![],
        depth_noise: 0.0,
        dropout: 0.0,
        seed: 0,
    };
    let r = render(&spec).unwrap();
    let table = r.labels.iter().filter(|&&l| l == 0).count();
    assert!(
        table > cam.width() * cam.height() / 2,
        "{table} table pixels of {}",
        cam.width() * cam.height()
    );
    // Every point lies on the table plane (world z = 0).
    let world = spec.camera_pose;
    assert!(r.cloud.points().iter().all(|p| (world * p).z.abs() < 1e-9));
}
