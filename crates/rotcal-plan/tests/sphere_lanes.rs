//! The sphere checker's lanes (several configurations at once, `ConfigurationSpace::states_valid`)
//! against the same checker one state at a time and against the parry path, on a sphere arm in
//! a scene of every primitive the fast path takes (boxes, spheres, capsules, cylinders), with
//! self-collision on.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rotcal_core::model::urdf::{load_urdf_str, UrdfOptions};
use rotcal_plan::collision::{
    ArmSpace, CollisionWorld, ModelOptions, MotionCheck, Obstacle, RobotCollisionModel, Shape,
};
use rotcal_plan::space::interpolate;
use rotcal_plan::ConfigurationSpace;

/// A six-joint arm whose links carry two to four balls each (axes z, y, y, x, y, x).
fn sphere_arm() -> rotcal_core::Robot {
    let axes = ["0 0 1", "0 1 0", "0 1 0", "1 0 0", "0 1 0", "1 0 0"];
    let offsets = [
        "0 0 0.15", "0 0 0.1", "0.35 0 0", "0.3 0 0", "0.1 0 0", "0.08 0 0",
    ];
    let mut urdf = String::from(r#"<robot name="balls"><link name="base"/>"#);
    for (k, (axis, offset)) in axes.iter().zip(offsets).enumerate() {
        let balls: String = (0..2 + k % 3)
            .map(|b| {
                let x = 0.08 * b as f64;
                let r = 0.06 - 0.008 * k as f64;
                format!(
                    r#"<collision><origin xyz="{x} 0.01 0.02"/><geometry><sphere radius="{r}"/></geometry></collision>"#
                )
            })
            .collect();
        let parent = if k == 0 {
            "base".to_string()
        } else {
            format!("l{k}")
        };
        urdf += &format!(
            r#"<link name="l{n}">{balls}</link>
               <joint name="j{n}" type="revolute"><parent link="{parent}"/><child link="l{n}"/>
                 <origin xyz="{offset}"/><axis xyz="{axis}"/>
                 <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>"#,
            n = k + 1
        );
    }
    urdf += "</robot>";
    load_urdf_str(&urdf, "balls.urdf", None, &UrdfOptions::default())
        .unwrap()
        .robot
}

fn scene() -> Vec<Obstacle> {
    let at = |x: f64, y: f64, z: f64, roll: f64| {
        Isometry3::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_euler_angles(roll, 0.3 * roll, 0.0),
        )
    };
    vec![
        Obstacle::new(
            Shape::Box {
                size: Vector3::new(0.3, 0.4, 0.05),
            },
            at(0.5, 0.2, 0.3, 0.4),
        ),
        Obstacle::new(Shape::Sphere { radius: 0.12 }, at(-0.3, 0.4, 0.5, 0.0)),
        Obstacle::new(
            Shape::Capsule {
                radius: 0.05,
                length: 0.5,
            },
            at(0.1, -0.5, 0.4, 1.0),
        ),
        Obstacle::new(
            Shape::Cylinder {
                radius: 0.07,
                length: 0.6,
            },
            at(-0.4, -0.3, 0.2, -0.6),
        ),
        Obstacle::new(
            Shape::Box {
                size: Vector3::new(2.0, 2.0, 0.02),
            },
            at(0.0, 0.0, -0.05, 0.0),
        ),
    ]
}

fn spaces() -> (ArmSpace<6>, ArmSpace<6>) {
    let robot = sphere_arm();
    let options = ModelOptions {
        self_collision: true,
        ignore_pairs_colliding_at_neutral: true,
        ..ModelOptions::default()
    };
    let model = RobotCollisionModel::from_robot(&robot, &options).unwrap();
    let make = || {
        ArmSpace::<6>::new(
            robot.clone(),
            model.clone(),
            CollisionWorld::new(&scene()).unwrap(),
            0.02,
        )
        .unwrap()
    };
    let (fast, mut slow) = (make(), make());
    assert!(fast.sphere_checker_active());
    assert!(!slow.set_sphere_checker(false));
    (fast, slow)
}

#[test]
fn lanes_agree_with_one_state_at_a_time() {
    let (fast, slow) = spaces();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let (lo, hi) = (fast.bounds().lower, fast.bounds().upper);
    let random = |rng: &mut ChaCha8Rng| -> [f64; 6] {
        std::array::from_fn(|i| rng.random_range(lo[i]..hi[i]))
    };
    // Random states, and runs of close states along random lines (near-contact groups).
    let mut states: Vec<[f64; 6]> = (0..600).map(|_| random(&mut rng)).collect();
    for _ in 0..40 {
        let (a, b) = (random(&mut rng), random(&mut rng));
        states.extend((0..=20).map(|k| interpolate(&a, &b, k as f64 / 20.0)));
    }
    let verdicts: Vec<bool> = states.iter().map(|s| fast.is_valid(s)).collect();
    for (s, &v) in states.iter().zip(&verdicts) {
        assert_eq!(
            v,
            slow.is_valid(s),
            "sphere and parry paths differ at {s:?}"
        );
    }
    let free: Vec<[f64; 6]> = states
        .iter()
        .zip(&verdicts)
        .filter(|(_, &v)| v)
        .map(|(s, _)| *s)
        .collect();
    let hit: Vec<[f64; 6]> = states
        .iter()
        .zip(&verdicts)
        .filter(|(_, &v)| !v)
        .map(|(s, _)| *s)
        .collect();
    assert!(
        free.len() > 300 && hit.len() > 300,
        "{} free, {} colliding",
        free.len(),
        hit.len()
    );
    // Consecutive groups of every size up to and past the lane count.
    for size in 1..=6 {
        for (group, v) in states.chunks(size).zip(verdicts.chunks(size)) {
            let all = v.iter().all(|&v| v);
            assert_eq!(fast.states_valid(group), all, "group {group:?}");
        }
    }
    // Groups of free states, and free groups with one colliding state in each position.
    for (k, group) in free.chunks_exact(4).enumerate() {
        assert!(fast.states_valid(group), "free group {group:?}");
        let mut one = group.to_vec();
        one[k % 4] = hit[k % hit.len()];
        assert!(!fast.states_valid(&one), "one colliding state in {one:?}");
    }
}

#[test]
fn sampled_motions_agree_with_their_samples() {
    let (mut fast, _) = spaces();
    fast.set_motion_check(MotionCheck::Discrete);
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let (lo, hi) = (fast.bounds().lower, fast.bounds().upper);
    let (mut free, mut blocked) = (0, 0);
    while free + blocked < 300 {
        let a: [f64; 6] = std::array::from_fn(|i| rng.random_range(lo[i]..hi[i]));
        let dir: [f64; 6] = std::array::from_fn(|_| rng.random_range(-1.5..1.5));
        let b: [f64; 6] = std::array::from_fn(|i| (a[i] + dir[i]).clamp(lo[i], hi[i]));
        if !fast.is_valid(&a) || !fast.is_valid(&b) {
            continue;
        }
        let n = (rotcal_plan::space::distance(&a, &b) / 0.02).ceil() as usize;
        let samples = (1..=n).all(|k| fast.is_valid(&interpolate(&a, &b, k as f64 / n as f64)));
        assert_eq!(fast.motion_valid(&a, &b), samples, "{a:?} -> {b:?}");
        if samples {
            free += 1;
        } else {
            blocked += 1;
        }
    }
    assert!(free > 30 && blocked > 30, "{free} free, {blocked} blocked");
}

/// The outcomes of awkward arm problems: start equal to goal, an empty world, a start in
/// collision or outside the limits, and a goal no path reaches (bounded time, not solved).
#[test]
fn arm_problems_have_clear_outcomes() {
    use rotcal_plan::planner::PlannerSpec;
    use rotcal_plan::{Limits, PlanError, Planner, Problem};
    let planner = PlannerSpec::motionbench(1.0).build().unwrap();
    let limits = Limits::new(3_000, std::time::Duration::from_secs(2));
    let (fast, _) = spaces();
    let free: [f64; 6] = [0.0, -0.3, 0.6, 0.0, 0.5, 0.0];
    assert!(fast.is_valid(&free));
    let same = planner
        .solve(
            &fast,
            &Problem {
                start: free,
                goal: free,
            },
            &limits,
            0,
        )
        .unwrap();
    assert!(same.solved && same.cost == 0.0, "{:?}", same.path);
    assert!(same.path.iter().all(|q| *q == free));
    // No obstacles: the straight motion.
    let robot = sphere_arm();
    let model = RobotCollisionModel::from_robot(&robot, &ModelOptions::default()).unwrap();
    let empty = ArmSpace::<6>::new(robot, model, CollisionWorld::new(&[]).unwrap(), 0.02).unwrap();
    let goal = [1.0, 0.4, -0.5, 1.0, -0.5, 2.0];
    let r = planner
        .solve(&empty, &Problem { start: free, goal }, &limits, 0)
        .unwrap();
    assert!(r.solved && r.path.len() == 2, "{:?}", r.path);
    // A start in collision (the arm folded into the floor), and one outside the limits.
    let (lo, hi) = (fast.bounds().lower, fast.bounds().upper);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let colliding = loop {
        let q: [f64; 6] = std::array::from_fn(|i| rng.random_range(lo[i]..hi[i]));
        if !fast.is_valid(&q) {
            break q;
        }
    };
    let e = planner
        .solve(
            &fast,
            &Problem {
                start: colliding,
                goal: free,
            },
            &limits,
            0,
        )
        .unwrap_err();
    assert_eq!(e, PlanError::InCollision { what: "start" });
    let mut outside = free;
    outside[2] = 3.5;
    assert!(matches!(
        planner.solve(
            &fast,
            &Problem {
                start: outside,
                goal: free
            },
            &limits,
            0
        ),
        Err(PlanError::OutOfBounds {
            what: "start",
            index: 2,
            ..
        })
    ));
    // The first link's outer ball boxed in: only joint 1 moves it, and a wall 0.1 to 0.5 m
    // from the axis on either side blocks its turn (joint 1 cannot go the other way round).
    let robot = sphere_arm();
    let model = RobotCollisionModel::from_robot(&robot, &ModelOptions::default()).unwrap();
    let wall = |phi: f64| {
        Obstacle::new(
            Shape::Box {
                size: Vector3::new(0.4, 0.01, 0.6),
            },
            Isometry3::from_parts(
                Translation3::new(0.3 * phi.cos(), 0.3 * phi.sin(), 0.1),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), phi),
            ),
        )
    };
    let space = |walls: &[Obstacle]| {
        ArmSpace::<6>::new(
            robot.clone(),
            model.clone(),
            CollisionWorld::new(walls).unwrap(),
            0.02,
        )
        .unwrap()
    };
    let (start, goal) = ([0.0; 6], [2.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    // Without the wall in the way the goal is reached.
    let open = planner
        .solve(&space(&[wall(-1.0)]), &Problem { start, goal }, &limits, 0)
        .unwrap();
    assert!(open.solved);
    let boxed = space(&[wall(1.0), wall(-1.0)]);
    if boxed.is_valid(&start) && boxed.is_valid(&goal) {
        let t = std::time::Instant::now();
        let r = planner
            .solve(&boxed, &Problem { start, goal }, &limits, 0)
            .unwrap();
        assert!(!r.solved, "a path past the wall: {:?}", r.path);
        assert!(t.elapsed() < std::time::Duration::from_secs(10));
    } else {
        panic!("the walled-in start or goal collides");
    }
}
