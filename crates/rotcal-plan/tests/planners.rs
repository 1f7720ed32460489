//! Every planner on the shipped paper scenarios: valid paths, determinism, errors, infeasibility.

mod common;

use std::time::Duration;

use common::{assert_path_valid, scenario};
use rotcal_plan::map::Map2;
use rotcal_plan::obstacles::{ConvexPolygon, Obstacle2};
use rotcal_plan::space::{distance, path_length};
use rotcal_plan::{
    Bounds, ConfigurationSpace, DynamicDomain, ImprovedRrt, ImprovedRrtSettings, Limits, PlanError,
    Planner, PostProcess, Problem, Rrt, RrtConnect, RrtConnectSettings, RrtSettings, RrtStar,
    RrtStarSettings,
};

fn check_all<const N: usize, S: ConfigurationSpace<N>>(
    space: &S,
    problem: &Problem<N>,
    step: f64,
    iters: usize,
) {
    let limits = Limits::new(iters, Duration::from_secs(10));
    let lower_bound = distance(&problem.start, &problem.goal);
    for seed in 0..3u64 {
        let results = [
            (
                "RRT",
                Rrt {
                    settings: RrtSettings::new(step),
                }
                .solve(space, problem, &limits, seed),
            ),
            (
                "RRT*",
                RrtStar {
                    settings: RrtStarSettings::new(step),
                }
                .solve(space, problem, &limits, seed),
            ),
            (
                "RRT-Connect",
                RrtConnect {
                    settings: RrtConnectSettings::new(step),
                }
                .solve(space, problem, &limits, seed),
            ),
            (
                "RRT-Connect (direct try, balanced, dynamic domain, shortest post-processing)",
                RrtConnect {
                    settings: RrtConnectSettings {
                        dynamic_domain: Some(DynamicDomain {
                            radius: 4.0 * step,
                            alpha: 1e-4,
                            min_radius: step,
                        }),
                        ..RrtConnectSettings::vamp(step, PostProcess::shortest())
                    },
                }
                .solve(space, problem, &limits, seed),
            ),
            (
                "Improved",
                ImprovedRrt {
                    settings: ImprovedRrtSettings::paper(step),
                }
                .solve(space, problem, &limits, seed),
            ),
        ];
        for (name, r) in results {
            let r = r.unwrap();
            assert!(r.solved, "{name} seed {seed} not solved");
            assert_path_valid(space, &r.path, &problem.start, &problem.goal, 0.5);
            assert!(
                (r.cost - path_length(&r.path)).abs() < 1e-9,
                "{name}: cost is not the path length"
            );
            assert!(
                r.cost >= lower_bound - 1e-9,
                "{name}: cost below the straight-line bound"
            );
            assert!(r.iterations <= iters && r.tree_nodes >= 2 && r.collision_checks > 0);
            // The tree: one root per tree (two for the bidirectional planners), every edge a
            // valid motion, start (and goal) among the roots.
            let t = &r.tree;
            assert_eq!(t.states.len(), r.tree_nodes);
            assert_eq!(t.parents.len(), r.tree_nodes);
            let roots: Vec<&[f64; N]> = (0..t.states.len())
                .filter(|&i| t.parents[i].is_none())
                .map(|i| &t.states[i])
                .collect();
            let two = name.starts_with("RRT-Connect") || name == "Improved";
            assert_eq!(roots.len(), if two { 2 } else { 1 }, "{name}");
            assert_eq!(roots[0], &problem.start);
            assert!(t.parents.iter().flatten().all(|&p| p < t.states.len()));
            assert_eq!(t.edges().count(), r.tree_nodes - roots.len());
            assert!(t.edges().all(|(a, b)| space.motion_valid(a, b)), "{name}");
            println!(
                "{name} seed {seed}: cost {:.1} raw {:.1} nodes {} iters {} checks {} time {:?}",
                r.cost, r.raw_cost, r.tree_nodes, r.iterations, r.collision_checks, r.time
            );
        }
    }
}

#[test]
fn all_planners_solve_the_2d_scenario() {
    let sc = scenario("paper_2d.toml");
    let (map, problem) = sc.map2().unwrap();
    check_all(&map, &problem, sc.settings.step, 5000);
}

#[test]
fn all_planners_solve_the_3d_scenario() {
    let sc = scenario("paper_3d.toml");
    let (map, problem) = sc.map3().unwrap();
    check_all(&map, &problem, sc.settings.step, 20000);
}

#[test]
fn same_seed_gives_the_same_path_and_other_seeds_differ() {
    let sc = scenario("paper_2d.toml");
    let (map, problem) = sc.map2().unwrap();
    let limits = Limits::new(5000, Duration::from_secs(10));
    let planner = ImprovedRrt {
        settings: ImprovedRrtSettings::paper(50.0),
    };
    let a = planner.solve(&map, &problem, &limits, 7).unwrap();
    let b = planner.solve(&map, &problem, &limits, 7).unwrap();
    let c = planner.solve(&map, &problem, &limits, 8).unwrap();
    assert_eq!(a.path, b.path);
    assert_eq!(a.tree_nodes, b.tree_nodes);
    assert_ne!(a.path, c.path);
    let rrt = Rrt {
        settings: RrtSettings::new(50.0),
    };
    assert_eq!(
        rrt.solve(&map, &problem, &limits, 3).unwrap().path,
        rrt.solve(&map, &problem, &limits, 3).unwrap().path
    );
}

#[test]
fn goal_in_collision_or_out_of_bounds_is_an_error() {
    let sc = scenario("paper_2d.toml");
    let (map, problem) = sc.map2().unwrap();
    let limits = Limits::new(100, Duration::from_secs(1));
    let planner = ImprovedRrt {
        settings: ImprovedRrtSettings::paper(50.0),
    };
    // The first obstacle is the disc centred on (300, 300).
    let inside = Problem {
        start: problem.start,
        goal: [300.0, 300.0],
    };
    assert_eq!(
        planner.solve(&map, &inside, &limits, 0).unwrap_err(),
        PlanError::InCollision { what: "goal" }
    );
    let outside = Problem {
        start: problem.start,
        goal: [1200.0, 500.0],
    };
    assert!(matches!(
        Rrt {
            settings: RrtSettings::new(50.0)
        }
        .solve(&map, &outside, &limits, 0),
        Err(PlanError::OutOfBounds {
            what: "goal",
            index: 0,
            ..
        })
    ));
    let nan = Problem {
        start: [f64::NAN, 0.0],
        goal: problem.goal,
    };
    assert!(matches!(
        planner.solve(&map, &nan, &limits, 0),
        Err(PlanError::NonFinite { what: "start", .. })
    ));
    let bad = ImprovedRrt {
        settings: ImprovedRrtSettings {
            step: -1.0,
            ..ImprovedRrtSettings::paper(50.0)
        },
    };
    assert!(matches!(
        bad.solve(&map, &problem, &limits, 0),
        Err(PlanError::InvalidSetting { name: "step", .. })
    ));
}

#[test]
fn an_enclosed_goal_is_not_solved_within_the_limits() {
    // The goal (500, 500) sits inside a closed square wall of four rectangles.
    let wall =
        |c: [f64; 2], s: [f64; 2]| Obstacle2::Polygon(ConvexPolygon::rectangle(c, s, 0.0).unwrap());
    let obstacles = vec![
        wall([500.0, 400.0], [220.0, 20.0]),
        wall([500.0, 600.0], [220.0, 20.0]),
        wall([400.0, 500.0], [20.0, 220.0]),
        wall([600.0, 500.0], [20.0, 220.0]),
    ];
    let map = Map2::new(
        Bounds::new([0.0, 0.0], [1000.0, 1000.0]).unwrap(),
        obstacles,
    )
    .unwrap();
    let problem = Problem {
        start: [50.0, 50.0],
        goal: [500.0, 500.0],
    };
    let limits = Limits::new(2000, Duration::from_secs(5));
    let t = std::time::Instant::now();
    for r in [
        Rrt {
            settings: RrtSettings::new(50.0),
        }
        .solve(&map, &problem, &limits, 1)
        .unwrap(),
        RrtStar {
            settings: RrtStarSettings::new(50.0),
        }
        .solve(&map, &problem, &limits, 1)
        .unwrap(),
        RrtConnect {
            settings: RrtConnectSettings::new(50.0),
        }
        .solve(&map, &problem, &limits, 1)
        .unwrap(),
        ImprovedRrt {
            settings: ImprovedRrtSettings::paper(50.0),
        }
        .solve(&map, &problem, &limits, 1)
        .unwrap(),
    ] {
        assert!(!r.solved);
        assert!(r.path.is_empty() && r.cost.is_infinite());
        assert_eq!(r.iterations, 2000);
    }
    // A time limit also stops the search.
    let short = Limits::new(usize::MAX, Duration::from_millis(20));
    let r = RrtConnect {
        settings: RrtConnectSettings::new(50.0),
    }
    .solve(&map, &problem, &short, 1)
    .unwrap();
    assert!(!r.solved && r.time < Duration::from_millis(500));
    assert!(t.elapsed() < Duration::from_secs(5));
}

#[test]
fn rrt_connect_with_direct_try_returns_the_straight_motion_when_it_is_free() {
    let map = Map2::new(Bounds::new([0.0, 0.0], [10.0, 10.0]).unwrap(), vec![]).unwrap();
    let problem = Problem {
        start: [1.0, 1.0],
        goal: [9.0, 8.0],
    };
    let limits = Limits::new(1000, Duration::from_secs(1));
    let r = RrtConnect {
        settings: RrtConnectSettings::vamp(0.5, PostProcess::shortest()),
    }
    .solve(&map, &problem, &limits, 3)
    .unwrap();
    assert!(r.solved);
    assert_eq!(r.path, vec![problem.start, problem.goal]);
    assert_eq!(r.iterations, 0);
    // Without it, the trees grow in steps of 0.5 first.
    let plain = RrtConnect {
        settings: RrtConnectSettings::new(0.5),
    }
    .solve(&map, &problem, &limits, 3)
    .unwrap();
    assert!(plain.iterations >= 1 && plain.path.len() > 2);
}
