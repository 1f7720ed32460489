//! MotionBenchMaker loader and runner on a few UR5 problems (skipped without ../shared).

mod common;

use std::time::Duration;

use rotcal_plan::collision::{ArmSpace, CollisionWorld};
use rotcal_plan::motionbench::{
    load_robot, run_scenario, srdf_disabled_pairs, vamp_reference, MbmOptions, MbmScenario,
};
use rotcal_plan::{
    ConfigurationSpace, Limits, Planner, PostProcess, Problem, RrtConnect, RrtConnectSettings,
};

#[test]
fn srdf_pairs_are_parsed() {
    let srdf = r#"<robot><disable_collisions link1="a" link2="b" reason="Adjacent" />
        <disable_collisions link1="c" link2="d" reason="Never"/></robot>"#;
    assert_eq!(
        srdf_disabled_pairs(srdf),
        vec![("a".into(), "b".into()), ("c".into(), "d".into())]
    );
}

#[test]
fn ur5_box_problems_load_and_plan() {
    let Some(dir) = common::mbm_dir() else { return };
    let sc = MbmScenario::from_file(dir.join("ur5/box.json")).unwrap();
    // README: 100 problems, 7 obstacles each (6 boxes, 1 cylinder).
    assert_eq!(sc.problems.len(), 100);
    assert!(sc.problems.iter().all(|p| p.obstacles.len() == 7));
    let robot = load_robot(&dir, "ur5").unwrap();
    assert_eq!(robot.robot.dof(), 6);
    assert!(
        robot.model.len() >= 30,
        "sphere model has {} bodies",
        robot.model.len()
    );
    let planner = RrtConnect {
        settings: RrtConnectSettings::vamp(1.0, PostProcess::paper()),
    };
    let mut checked = 0;
    for p in sc.problems.iter().take(5) {
        let world = CollisionWorld::new(&p.obstacles().unwrap()).unwrap();
        let space =
            ArmSpace::<6>::new(robot.robot.clone(), robot.model.clone(), world, 0.02).unwrap();
        let q = |v: &[f64]| <[f64; 6]>::try_from(v).unwrap();
        let problem = Problem {
            start: q(&p.start),
            goal: q(&p.goal),
        };
        if !space.is_valid(&problem.start) || !space.is_valid(&problem.goal) {
            continue;
        }
        let r = planner
            .solve(
                &space,
                &problem,
                &Limits::new(200_000, Duration::from_secs(2)),
                0,
            )
            .unwrap();
        assert!(r.solved, "problem {} not solved", p.id);
        common::assert_path_valid(&space, &r.path, &problem.start, &problem.goal, 0.01);
        checked += 1;
    }
    assert!(
        checked >= 3,
        "only {checked} of 5 problems valid under the sphere model"
    );
    let report = run_scenario(
        &robot,
        &sc,
        &MbmOptions {
            max_problems: Some(5),
            ..MbmOptions::default()
        },
    )
    .unwrap();
    assert_eq!(report.problems, 5);
    assert_eq!(report.solved, report.valid);
    assert!(report.mean_length_smoothed.is_finite() && report.p95_time_s >= report.median_time_s);
    assert!(report.mean_length_smoothed <= report.mean_length_pruned + 1e-9);
}

#[test]
fn every_valid_ur5_box_problem_is_solved_and_smoothing_never_lengthens() {
    let Some(dir) = common::mbm_dir() else { return };
    let robot = load_robot(&dir, "ur5").unwrap();
    let sc = MbmScenario::from_file(dir.join("ur5/box.json")).unwrap();
    let report = run_scenario(&robot, &sc, &MbmOptions::default()).unwrap();
    // README: all 100 box problems have a collision-free start and goal under the sphere model.
    assert_eq!((report.problems, report.valid), (100, 100));
    assert_eq!(report.solved, report.valid, "{report:?}");
    assert_eq!(report.lengthened, 0, "{report:?}");
    assert!(report.mean_length_smoothed <= report.mean_length_pruned);
    assert!(report.mean_length_pruned < report.mean_length_raw);
    assert!(report.median_post_time_s <= report.median_time_s);
}

#[test]
fn hardest_panda_bookshelf_thin_problem_is_solved_with_vamp_options() {
    let Some(dir) = common::mbm_dir() else { return };
    let robot = load_robot(&dir, "panda").unwrap();
    let sc = MbmScenario::from_file(dir.join("panda/bookshelf_thin.json")).unwrap();
    // Problem 89: VAMP's reference run needs 10274 iterations, the most in this scenario; plain
    // RRT-Connect left it unsolved within 2 s before.
    let p = sc.problems.iter().find(|p| p.id == 89).unwrap();
    let world = CollisionWorld::new(&p.obstacles().unwrap()).unwrap();
    let space = ArmSpace::<7>::new(robot.robot.clone(), robot.model.clone(), world, 0.02).unwrap();
    let q = |v: &[f64]| <[f64; 7]>::try_from(v).unwrap();
    let problem = Problem {
        start: q(&p.start),
        goal: q(&p.goal),
    };
    let planner = RrtConnect {
        settings: RrtConnectSettings::vamp(1.0, PostProcess::shortest()),
    };
    for seed in 0..3 {
        let r = planner
            .solve(
                &space,
                &problem,
                &Limits::new(200_000, Duration::from_secs(2)),
                seed,
            )
            .unwrap();
        assert!(r.solved, "seed {seed}: {} iterations", r.iterations);
        common::assert_path_valid(&space, &r.path, &problem.start, &problem.goal, 0.01);
        assert!(r.cost <= r.pruned_cost + 1e-9 && r.pruned_cost <= r.raw_cost + 1e-9);
    }
}

#[test]
fn vamp_reference_matches_the_readme_table() {
    let Some(dir) = common::mbm_dir() else { return };
    let json = dir.join("vamp_reference_timing.json");
    let ur5 = vamp_reference(&json, "ur5").unwrap();
    let panda = vamp_reference(&json, "panda").unwrap();
    // README: (valid, solved, plan median µs, simplify median µs) per scenario.
    let readme_ur5 = [
        (100, 100, 37.3, 127.9),
        (100, 100, 38.7, 107.4),
        (96, 96, 37.4, 114.7),
        (95, 95, 68.8, 188.1),
        (99, 99, 68.2, 205.3),
    ];
    let readme_panda = [
        (99, 99, 34.0, 108.7),
        (100, 100, 90.6, 141.1),
        (100, 100, 41.7, 99.8),
        (100, 100, 43.2, 102.2),
        (100, 100, 48.6, 119.1),
    ];
    for (rows, readme) in [(&ur5, &readme_ur5), (&panda, &readme_panda)] {
        for (r, &(valid, solved, plan, simp)) in rows.iter().zip(readme.iter()) {
            assert_eq!((r.valid, r.solved), (valid, solved), "{r:?}");
            assert!((r.median_plan_s * 1e6 - plan).abs() <= 0.051, "{r:?}");
            assert!((r.median_simplify_s * 1e6 - simp).abs() <= 0.051, "{r:?}");
            assert!(r.p95_plan_s >= r.median_plan_s && r.median_total_s > r.median_plan_s);
        }
    }
    assert!(vamp_reference(&json, "kuka").is_err());
}
