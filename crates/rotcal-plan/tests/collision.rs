//! The arm collision world: analytic distances, padding, STL meshes, self-collision pairs, and
//! pose-to-pose planning among three workstations.

mod common;

use std::time::Duration;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rotcal_core::mesh::{MeshFormat, TriMesh};
use rotcal_core::robots::rotcal6;
use rotcal_plan::collision::{
    plan_between_poses, three_workstations, ArmSpace, CollisionWorld, ModelOptions, Obstacle,
    RobotCollisionModel, Shape,
};
use rotcal_plan::{ConfigurationSpace, ImprovedRrt, ImprovedRrtSettings, Limits};

const R: f64 = 0.06;

fn capsule_space(obstacles: &[Obstacle], padding: f64) -> ArmSpace<6> {
    let robot = rotcal6();
    let opts = ModelOptions {
        padding,
        ..ModelOptions::default()
    };
    let model = RobotCollisionModel::capsules(&robot, R, &opts).unwrap();
    ArmSpace::new(robot, model, CollisionWorld::new(obstacles).unwrap(), 0.02).unwrap()
}

fn sphere(at: Point3<f64>, radius: f64) -> Obstacle {
    Obstacle::new(
        Shape::Sphere { radius },
        Isometry3::translation(at.x, at.y, at.z),
    )
}

/// Distance from `p` to the capsule chain of rotcal6 at `q`, from FK joint origins directly.
fn chain_distance(q: &[f64; 6], p: &Point3<f64>) -> f64 {
    let robot = rotcal6();
    let mut data = robot.kinematics_data();
    robot.forward_kinematics(q, &mut data).unwrap();
    let mut pts: Vec<Point3<f64>> = (0..6)
        .map(|j| Point3::from(data.joint_pose(j).translation.vector))
        .collect();
    pts.push(Point3::from(robot.fk(q).unwrap().translation.vector));
    pts.windows(2)
        .map(|w| {
            let d = w[1] - w[0];
            let t = if d.norm_squared() > 0.0 {
                ((p - w[0]).dot(&d) / d.norm_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (p - (w[0] + t * d)).norm()
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn capsule_distance_matches_the_segment_chain() {
    let q = [0.3, -0.4, 0.5, 0.2, 0.7, -0.3];
    for p in [
        Point3::new(0.9, 0.6, 1.0),
        Point3::new(-0.5, 0.4, 0.2),
        Point3::new(0.2, -0.8, 1.3),
    ] {
        let space = capsule_space(&[sphere(p, 0.05)], 0.0);
        let expected = chain_distance(&q, &p) - R - 0.05;
        assert!(expected > 0.0);
        assert!(
            (space.distance(&q) - expected).abs() < 1e-9,
            "{} vs {expected}",
            space.distance(&q)
        );
        assert!(space.is_valid(&q));
    }
    // A ball on the TCP collides.
    let tcp = rotcal6().fk(&q).unwrap().translation.vector;
    let space = capsule_space(&[sphere(Point3::from(tcp), 0.02)], 0.0);
    assert!(!space.is_valid(&q));
    assert_eq!(space.distance(&q), 0.0);
}

#[test]
fn padding_turns_a_near_miss_into_a_collision() {
    let q = [0.0; 6];
    let p = Point3::new(0.9, 0.6, 1.0);
    let gap = chain_distance(&q, &p) - R - 0.05;
    let near = sphere(p, 0.05);
    assert!(capsule_space(std::slice::from_ref(&near), 0.0).is_valid(&q));
    assert!(capsule_space(std::slice::from_ref(&near), 0.9 * gap).is_valid(&q));
    assert!(!capsule_space(std::slice::from_ref(&near), 1.1 * gap).is_valid(&q));
}

#[test]
fn broad_phase_with_many_obstacles_agrees_with_single_checks() {
    // 60 small balls on a grid; validity with all of them equals "valid against each alone".
    let obstacles: Vec<Obstacle> = (0..98)
        .map(|k| {
            Point3::new(
                -0.9 + 0.3 * (k % 7) as f64,
                -0.9 + 0.3 * ((k / 7) % 7) as f64,
                0.3 + 0.4 * (k / 49) as f64,
            )
        })
        .filter(|p| p.x.hypot(p.y) > 0.25) // keep clear of the column above the base
        .map(|p| sphere(p, 0.06))
        .collect();
    assert!(obstacles.len() > 60);
    let all = capsule_space(&obstacles, 0.0);
    let singles: Vec<ArmSpace<6>> = obstacles
        .iter()
        .map(|o| capsule_space(std::slice::from_ref(o), 0.0))
        .collect();
    let robot = rotcal6();
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(5);
    let qs: Vec<[f64; 6]> = (0..200)
        .map(|_| <[f64; 6]>::try_from(robot.random_configuration(&mut rng)).unwrap())
        .collect();
    let batch = all.batch_valid(&qs);
    let mut invalid = 0;
    for (q, b) in qs.iter().zip(&batch) {
        let expected = singles.iter().all(|s| s.is_valid(q));
        assert_eq!(*b, expected);
        invalid += usize::from(!expected);
    }
    assert!(
        invalid > 10 && invalid < 190,
        "{invalid} invalid of 200: test not discriminating"
    );
}

#[test]
fn stl_meshes_read_and_collide() {
    // A unit cube as ASCII STL (12 triangles), and the same as binary.
    let v = |i: usize| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64];
    let faces = [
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
    let mut ascii = String::from("solid cube\n");
    let mut binary = vec![0u8; 80];
    binary.extend_from_slice(&(faces.len() as u32).to_le_bytes());
    for f in &faces {
        ascii.push_str("facet normal 0 0 0\nouter loop\n");
        binary.extend_from_slice(&[0u8; 12]);
        for &i in f {
            let p = v(i);
            ascii.push_str(&format!("vertex {} {} {}\n", p[0], p[1], p[2]));
            for c in p {
                binary.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
        ascii.push_str("endloop\nendfacet\n");
        binary.extend_from_slice(&[0u8; 2]);
    }
    ascii.push_str("endsolid cube\n");
    // The workspace's one mesh reader (rotcal_core::mesh) reads both encodings alike.
    let a = TriMesh::parse(ascii.as_bytes(), MeshFormat::Stl).unwrap();
    let b = TriMesh::parse(&binary, MeshFormat::Stl).unwrap();
    assert_eq!(a.triangles().len(), 12);
    let corners = |m: &TriMesh| (0..12).map(|t| m.corners(t)).collect::<Vec<_>>();
    assert_eq!(corners(&a), corners(&b));
    assert!(TriMesh::parse(b"solid x\nvertex 1 2\n", MeshFormat::Stl).is_err());

    let dir = std::env::temp_dir().join(format!("rotcal_plan_stl_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("cube.stl");
    std::fs::write(&path, &binary).unwrap();
    // A 0.2 m cube (scaled mesh) around the TCP at q = 0 collides; moved 0.5 m aside it does not.
    let q = [0.0; 6];
    let tcp = rotcal6().fk(&q).unwrap().translation.vector;
    let mesh = |offset: f64| {
        Obstacle::new(
            Shape::Mesh {
                path: path.clone(),
                filename: path.display().to_string(),
                scale: Vector3::repeat(0.2),
            },
            Isometry3::translation(tcp.x - 0.1, tcp.y - 0.1 + offset, tcp.z - 0.1),
        )
    };
    assert!(!capsule_space(&[mesh(0.0)], 0.0).is_valid(&q));
    assert!(capsule_space(&[mesh(0.6)], 0.0).is_valid(&q));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn link_geometry_model_with_self_collision_pairs() {
    let robot = rotcal6();
    let on = RobotCollisionModel::from_robot(
        &robot,
        &ModelOptions {
            self_collision: true,
            ..ModelOptions::default()
        },
    )
    .unwrap();
    let off = RobotCollisionModel::from_robot(&robot, &ModelOptions::default()).unwrap();
    let n = on.len();
    assert!(
        n >= 6,
        "rotcal6 has collision shapes on every link, got {n}"
    );
    assert_eq!(off.self_pair_count(), 0);
    // Adjacent pairs are excluded: fewer than all pairs, but non-adjacent ones remain.
    assert!(on.self_pair_count() > 0 && on.self_pair_count() < n * (n - 1) / 2);
    let bad = ModelOptions {
        allowed_pairs: vec![("nope".into(), "base".into())],
        ..ModelOptions::default()
    };
    assert!(RobotCollisionModel::from_robot(&robot, &bad).is_err());
    // rotcal6's coarse envelope overlaps at home (forearm capsule and wrist sphere): without the
    // default-collision rule home is a self-collision, with it the remaining pairs still bite.
    let self_only = ArmSpace::<6>::new(
        robot.clone(),
        on.clone(),
        CollisionWorld::new(&[]).unwrap(),
        0.02,
    )
    .unwrap();
    assert!(!self_only.is_valid(&[0.0; 6]));
    let opts = ModelOptions {
        self_collision: true,
        ignore_pairs_colliding_at_neutral: true,
        ..ModelOptions::default()
    };
    let on = RobotCollisionModel::from_robot(&robot, &opts).unwrap();
    assert!(on.self_pair_count() > 0);
    let self_only = ArmSpace::<6>::new(
        robot.clone(),
        on.clone(),
        CollisionWorld::new(&[]).unwrap(),
        0.02,
    )
    .unwrap();
    assert!(self_only.is_valid(&[0.0; 6]));
    let space = ArmSpace::<6>::new(
        robot.clone(),
        on,
        CollisionWorld::new(&three_workstations()).unwrap(),
        0.02,
    )
    .unwrap();
    // The home pose is free of the scene and of itself.
    assert!(space.is_valid(&[0.0; 6]));
    assert!(ArmSpace::<5>::new(robot, off, CollisionWorld::new(&[]).unwrap(), 0.02).is_err());
}

fn down_pose(azimuth_deg: f64, radius: f64, z: f64) -> Isometry3<f64> {
    let a = azimuth_deg.to_radians();
    Isometry3::from_parts(
        Translation3::new(radius * a.cos(), radius * a.sin(), z),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a)
            * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::PI),
    )
}

#[test]
fn plans_between_two_workstations() {
    let space = capsule_space(&three_workstations(), 0.0);
    let start = down_pose(-75.0, 0.7, 0.45);
    let goal = down_pose(75.0, 0.7, 0.45);
    let planner = ImprovedRrt {
        settings: ImprovedRrtSettings::paper(0.3),
    };
    let plan = plan_between_poses(
        &space,
        &planner,
        &start,
        &goal,
        &Limits::new(20000, Duration::from_secs(5)),
        1,
    )
    .unwrap();
    assert!(plan.result.solved);
    let robot = rotcal6();
    for (q, pose) in [(plan.start_q, start), (plan.goal_q, goal)] {
        let fk = robot.fk(&q).unwrap();
        assert!((fk.translation.vector - pose.translation.vector).norm() < 1e-6);
        assert!(fk.rotation.angle_to(&pose.rotation) < 1e-6);
    }
    common::assert_path_valid(
        &space,
        &plan.result.path,
        &plan.start_q,
        &plan.goal_q,
        0.005,
    );
    // An unreachable pose is an error, not a panic.
    assert!(plan_between_poses(
        &space,
        &planner,
        &start,
        &down_pose(0.0, 3.0, 0.5),
        &Limits::new(10, Duration::from_secs(1)),
        1
    )
    .is_err());
}

#[test]
fn shipped_scene_file_matches_the_builtin_scene() {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/scenes/three_workstations.toml");
    let file = rotcal_plan::collision::load_scene(&path).unwrap();
    let builtin = three_workstations();
    assert_eq!(file.len(), builtin.len());
    for (a, b) in file.iter().zip(&builtin) {
        assert_eq!(a.shape, b.shape);
        assert!((a.origin.translation.vector - b.origin.translation.vector).norm() < 1e-12);
        assert!(a.origin.rotation.angle_to(&b.origin.rotation) < 1e-12);
    }
    assert!(rotcal_plan::collision::load_scene(path.with_file_name("missing.toml")).is_err());
}
