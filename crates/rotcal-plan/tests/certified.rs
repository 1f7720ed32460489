//! Certified motion checks (`MotionCheck::Certified`): a thin obstacle between two samples of
//! the discrete check is found, certified motions are collision-free under a dense re-check,
//! and the paths planned on shipped MotionBenchMaker problems pass a 0.001 rad re-check.

mod common;

use std::time::Duration;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rotcal_core::model::urdf::{load_urdf_str, UrdfOptions};
use rotcal_core::robots::rotcal6;
use rotcal_plan::collision::{
    three_workstations, ArmSpace, CollisionWorld, ModelOptions, MotionCheck, Obstacle,
    RobotCollisionModel, Shape,
};
use rotcal_plan::motionbench::{load_robot, MbmOptions, MbmScenario, SCENARIOS};
use rotcal_plan::space::{distance, interpolate};
use rotcal_plan::{
    ConfigurationSpace, Limits, Planner, PostProcess, Problem, RrtConnect, RrtConnectSettings,
};

/// A one-joint arm (about z) carrying a 5 mm ball 1 m out along x.
fn one_ball_arm() -> rotcal_core::Robot {
    let urdf = r#"<robot name="stick">
      <link name="base"/>
      <link name="tip"><collision><origin xyz="1 0 0"/><geometry><sphere radius="0.005"/></geometry></collision></link>
      <joint name="j1" type="revolute"><parent link="base"/><child link="tip"/>
        <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
    </robot>"#;
    load_urdf_str(urdf, "stick.urdf", None, &UrdfOptions::default())
        .unwrap()
        .robot
}

/// A plate 2 mm thick across the ball's circle at azimuth `phi` (radial, vertical).
fn plate(phi: f64) -> Obstacle {
    Obstacle::new(
        Shape::Box {
            size: Vector3::new(0.2, 0.002, 0.1),
        },
        Isometry3::from_parts(
            Translation3::new(phi.cos(), phi.sin(), 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), phi),
        ),
    )
}

#[test]
fn a_thin_obstacle_between_two_samples_is_found() {
    let robot = one_ball_arm();
    let model = RobotCollisionModel::from_robot(&robot, &ModelOptions::default()).unwrap();
    // Samples every 0.02 rad from -0.3: at 0.00 and 0.02 the ball is 10 mm from the plate at
    // 0.01 rad, more than its 5 mm radius plus the plate's 1 mm half thickness.
    let world = CollisionWorld::new(&[plate(0.01)]).unwrap();
    let mut space = ArmSpace::<1>::new(robot, model, world, 0.02).unwrap();
    assert!(space.sphere_checker_active());
    let (a, b, clear) = ([-0.3], [0.3], [-0.05]);
    for spheres in [true, false] {
        space.set_sphere_checker(spheres);
        assert!(space.is_valid(&a) && space.is_valid(&b));
        // The default samples motions while searching and certifies returned paths.
        assert_eq!(space.motion_check(), MotionCheck::CertifiedPath);
        assert!(space.motion_valid(&a, &b));
        assert_eq!(space.certify_motion(&a, &b), Some(false));
        assert_eq!(space.certify_motion(&a, &clear), Some(true));
        space.set_motion_check(MotionCheck::Certified);
        assert!(
            !space.motion_valid(&a, &b),
            "spheres {spheres}: certified passed"
        );
        assert!(
            space.motion_valid(&a, &clear),
            "spheres {spheres}: free motion refused"
        );
        assert!(space.motion_valid(&clear, &a));
        assert_eq!(space.certify_motion(&a, &b), None);
        space.set_motion_check(MotionCheck::Discrete);
        assert!(
            space.motion_valid(&a, &b),
            "spheres {spheres}: the sampled check passes"
        );
        assert_eq!(space.certify_motion(&a, &b), None);
        space.set_motion_check(MotionCheck::CertifiedPath);
    }
}

/// A two-joint arm: about z, then about y at the base, carrying the same ball 1 m out.
fn two_joint_ball_arm() -> rotcal_core::Robot {
    let urdf = r#"<robot name="stick2">
      <link name="base"/><link name="turn"/>
      <link name="tip"><collision><origin xyz="1 0 0"/><geometry><sphere radius="0.005"/></geometry></collision></link>
      <joint name="j1" type="revolute"><parent link="base"/><child link="turn"/>
        <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
      <joint name="j2" type="revolute"><parent link="turn"/><child link="tip"/>
        <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    </robot>"#;
    load_urdf_str(urdf, "stick2.urdf", None, &UrdfOptions::default())
        .unwrap()
        .robot
}

#[test]
fn a_returned_path_through_a_thin_obstacle_is_replanned_or_not_solved() {
    let planner = RrtConnect {
        settings: RrtConnectSettings::vamp(1.0, PostProcess::paper()),
    };
    let limits = Limits::new(20_000, Duration::from_secs(5));
    // One joint: the only way from -0.3 to 0.3 crosses the plate.
    let robot = one_ball_arm();
    let model = RobotCollisionModel::from_robot(&robot, &ModelOptions::default()).unwrap();
    let world = CollisionWorld::new(&[plate(0.01)]).unwrap();
    let mut space = ArmSpace::<1>::new(robot, model, world, 0.02).unwrap();
    let problem = Problem {
        start: [-0.3],
        goal: [0.3],
    };
    space.set_motion_check(MotionCheck::Discrete);
    assert!(planner.solve(&space, &problem, &limits, 0).unwrap().solved);
    space.set_motion_check(MotionCheck::CertifiedPath);
    let r = planner.solve(&space, &problem, &limits, 0).unwrap();
    assert!(
        !r.solved,
        "a path through the plate was reported: {:?}",
        r.path
    );
    // Two joints: the ball can pass over the plate; the re-planned path is certified.
    let robot = two_joint_ball_arm();
    let model = RobotCollisionModel::from_robot(&robot, &ModelOptions::default()).unwrap();
    let world = CollisionWorld::new(&[plate(0.01)]).unwrap();
    let space = ArmSpace::<2>::new(robot, model, world, 0.02).unwrap();
    let problem = Problem {
        start: [-0.3, 0.0],
        goal: [0.3, 0.0],
    };
    let r = planner.solve(&space, &problem, &limits, 0).unwrap();
    assert!(r.solved);
    for w in r.path.windows(2) {
        assert_eq!(space.certify_motion(&w[0], &w[1]), Some(true));
        let n = (distance(&w[0], &w[1]) / 1e-4).ceil() as usize;
        for k in 0..=n {
            assert!(space.is_valid(&interpolate(&w[0], &w[1], k as f64 / n as f64)));
        }
    }
}

/// Random motions between valid states; every certified one must be free at every `dense` rad
/// along it. Returns (certified, refused).
fn certified_implies_free<const N: usize>(
    space: &ArmSpace<N>,
    motions: usize,
    dense: f64,
    seed: u64,
) -> (usize, usize) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let bounds = *space.bounds();
    let (mut certified, mut refused) = (0, 0);
    while certified + refused < motions {
        let a = bounds.sample(&mut rng);
        if !space.is_valid(&a) {
            continue;
        }
        // Both ends anywhere: long motions, many of them through obstacles.
        let b = bounds.sample(&mut rng);
        if !space.is_valid(&b) {
            continue;
        }
        if space.motion_valid(&a, &b) {
            let n = (distance(&a, &b) / dense).ceil() as usize;
            for k in 0..=n {
                let q = interpolate(&a, &b, k as f64 / n as f64);
                assert!(space.is_valid(&q), "certified motion collides at {q:?}");
            }
            certified += 1;
        } else {
            refused += 1;
        }
    }
    (certified, refused)
}

#[test]
fn certified_motions_are_free_under_a_dense_recheck() {
    // rotcal6's capsules among the three workstations and two shelves at shoulder height
    // (the parry path), 1e-4 rad re-check.
    let robot = rotcal6();
    let model = RobotCollisionModel::capsules(&robot, 0.06, &ModelOptions::default()).unwrap();
    let mut obstacles = three_workstations();
    for y in [-0.35, 0.35] {
        obstacles.push(Obstacle::new(
            Shape::Box {
                size: Vector3::new(0.3, 0.05, 0.4),
            },
            Isometry3::translation(0.45, y, 0.7),
        ));
    }
    let world = CollisionWorld::new(&obstacles).unwrap();
    let mut space = ArmSpace::<6>::new(robot, model, world, 0.02).unwrap();
    space.set_motion_check(MotionCheck::Certified);
    let (certified, refused) = certified_implies_free(&space, 40, 1e-4, 3);
    assert!(
        certified > 10 && refused > 10,
        "{certified} certified, {refused} refused: both must occur"
    );
}

#[test]
fn certified_mbm_motions_are_free_under_a_dense_recheck() {
    let Some(dir) = common::mbm_dir() else { return };
    for (name, scenario) in [("ur5", "table_pick"), ("panda", "bookshelf_thin")] {
        let robot = load_robot(&dir, name).unwrap();
        let sc = MbmScenario::from_file(dir.join(name).join(format!("{scenario}.json"))).unwrap();
        let p = &sc.problems[0];
        let world = CollisionWorld::new(&p.obstacles().unwrap()).unwrap();
        let (certified, refused) = if name == "ur5" {
            let mut space = ArmSpace::<6>::new(robot.robot, robot.model, world, 0.02).unwrap();
            space.set_motion_check(MotionCheck::Certified);
            assert!(space.sphere_checker_active());
            certified_implies_free(&space, 60, 1e-4, 5)
        } else {
            let mut space = ArmSpace::<7>::new(robot.robot, robot.model, world, 0.02).unwrap();
            space.set_motion_check(MotionCheck::Certified);
            assert!(space.sphere_checker_active());
            certified_implies_free(&space, 60, 1e-4, 5)
        };
        assert!(
            certified > 10 && refused > 10,
            "{name}: {certified} certified, {refused} refused"
        );
    }
}

/// Plans every problem of every shipped scenario and re-checks every returned path with the
/// sphere checker every 0.001 rad.
fn planned_paths_pass_a_dense_recheck<const N: usize>(name: &str) {
    let Some(dir) = common::mbm_dir() else { return };
    let robot = load_robot(&dir, name).unwrap();
    let planner = RrtConnect {
        settings: RrtConnectSettings::vamp(1.0, PostProcess::paper()),
    };
    let (mut paths, mut valid) = (0, 0);
    for sc in SCENARIOS {
        let file = MbmScenario::from_file(dir.join(name).join(format!("{sc}.json"))).unwrap();
        for p in &file.problems {
            let world = CollisionWorld::new(&p.obstacles().unwrap()).unwrap();
            // The runner's sampling (VAMP's resolution): the coarsest the search gets.
            let space = ArmSpace::<N>::new(
                robot.robot.clone(),
                robot.model.clone(),
                world,
                MbmOptions::default().resolution,
            )
            .unwrap();
            let q = |v: &[f64]| <[f64; N]>::try_from(v).unwrap();
            let problem = Problem {
                start: q(&p.start),
                goal: q(&p.goal),
            };
            if !space.is_valid(&problem.start) || !space.is_valid(&problem.goal) {
                continue;
            }
            valid += 1;
            let r = planner
                .solve(
                    &space,
                    &problem,
                    &Limits::new(500_000, Duration::from_secs(5)),
                    0,
                )
                .unwrap();
            if !r.solved {
                continue;
            }
            for w in r.path.windows(2) {
                let n = (distance(&w[0], &w[1]) / 1e-3).ceil().max(1.0) as usize;
                for k in 0..=n {
                    let x = interpolate(&w[0], &w[1], k as f64 / n as f64);
                    assert!(
                        space.is_valid(&x),
                        "{name} {sc} problem {}: collides at {x:?}",
                        p.id
                    );
                }
            }
            paths += 1;
        }
    }
    eprintln!("{name}: {paths} of {valid} valid problems solved and re-checked");
    assert!(
        paths * 10 >= valid * 9 && paths > 0,
        "{name}: only {paths} of {valid} valid problems solved"
    );
}

#[test]
fn planned_ur5_paths_pass_a_dense_recheck() {
    planned_paths_pass_a_dense_recheck::<6>("ur5");
}

#[test]
fn planned_panda_paths_pass_a_dense_recheck() {
    planned_paths_pass_a_dense_recheck::<7>("panda");
}
