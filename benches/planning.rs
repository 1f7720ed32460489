//! Planning benches: the improved RRT on the paper's 2-D and 3-D scenarios (Tables 5 and 6),
//! one arm-vs-scene collision check (rotcal6 capsules among three workstations), one
//! pose-to-pose arm plan, and MotionBenchMaker (`../shared/motionbenchmaker`, skipped when
//! absent): the runner over every UR5 and Panda problem (printed once, beside VAMP's reference
//! timing), one UR5 sphere-model validity check on the fast path and on the parry path, four
//! collision-free configurations in the sphere checker's lanes against one at a time, one
//! certified edge (segments of UR5 `box` paths), and one UR5 `box` plan.
//!
//! Run: `cargo bench --bench planning`. Figures are recorded in BENCHMARKS.md (older logs: benches/results/planning.txt). Each
//! planning iteration uses the next seed, so the time distribution covers many random trees;
//! the mean path cost over the same seeds is printed before the timing.

use std::cell::Cell;
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rotcal::core::robots::rotcal6;
use rotcal::plan::collision::{
    plan_batch, plan_between_poses, three_workstations, ArmSpace, CollisionWorld, ModelOptions,
    MotionCheck, RobotCollisionModel,
};
use rotcal::plan::motionbench::{
    comparison_to_markdown, load_robot, reports_to_markdown, run_motionbenchmaker, vamp_reference,
    MbmOptions, MbmScenario,
};
use rotcal::plan::scenario::Scenario;
use rotcal::plan::{
    ConfigurationSpace, ImprovedRrt, ImprovedRrtSettings, Limits, Planner, PostProcess, Problem,
    RrtConnect, RrtConnectSettings,
};

fn scenario(name: &str) -> Scenario {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("data/scenarios")
        .join(name);
    Scenario::from_file(path).expect("shipped scenario")
}

fn report_cost<const N: usize, S: ConfigurationSpace<N>>(
    label: &str,
    space: &S,
    problem: &Problem<N>,
    planner: &ImprovedRrt,
    limits: &Limits,
) {
    let runs: Vec<_> = (0..200)
        .map(|s| planner.solve(space, problem, limits, s).unwrap())
        .collect();
    let solved: Vec<_> = runs.iter().filter(|r| r.solved).collect();
    let mean_cost = solved.iter().map(|r| r.cost).sum::<f64>() / solved.len() as f64;
    let mean_nodes = solved.iter().map(|r| r.tree_nodes as f64).sum::<f64>() / solved.len() as f64;
    println!(
        "{label}: solved {}/200, mean cost {mean_cost:.1}, mean tree nodes {mean_nodes:.1}",
        solved.len()
    );
}

fn bench_maps(c: &mut Criterion) {
    let sc2 = scenario("paper_2d.toml");
    let (map2, p2) = sc2.map2().unwrap();
    let planner2 = ImprovedRrt {
        settings: ImprovedRrtSettings::paper(sc2.settings.step),
    };
    let limits2 = Limits::new(sc2.settings.max_iterations, Duration::from_secs(1));
    report_cost("improved RRT 2-D", &map2, &p2, &planner2, &limits2);
    let seed = Cell::new(0u64);
    c.bench_function("improved_rrt_2d_paper_map", |b| {
        b.iter(|| {
            seed.set(seed.get() + 1);
            black_box(planner2.solve(&map2, &p2, &limits2, seed.get()).unwrap())
        })
    });

    let sc3 = scenario("paper_3d.toml");
    let (map3, p3) = sc3.map3().unwrap();
    let planner3 = ImprovedRrt {
        settings: ImprovedRrtSettings::paper(sc3.settings.step),
    };
    let limits3 = Limits::new(sc3.settings.max_iterations, Duration::from_secs(1));
    report_cost("improved RRT 3-D", &map3, &p3, &planner3, &limits3);
    c.bench_function("improved_rrt_3d_hex_prisms", |b| {
        b.iter(|| {
            seed.set(seed.get() + 1);
            black_box(planner3.solve(&map3, &p3, &limits3, seed.get()).unwrap())
        })
    });
}

fn arm_space() -> ArmSpace<6> {
    let robot = rotcal6();
    let model = RobotCollisionModel::capsules(&robot, 0.06, &ModelOptions::default()).unwrap();
    ArmSpace::new(
        robot,
        model,
        CollisionWorld::new(&three_workstations()).unwrap(),
        0.02,
    )
    .unwrap()
}

/// `plan_batch` over 16 seeded problems in the three-workstation cell, on a pool of 1 and of 2
/// threads: the thread scaling of planning many problems in one world.
fn bench_plan_batch(c: &mut Criterion) {
    let space = arm_space();
    let robot = rotcal6();
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let mut free = Vec::new();
    while free.len() < 32 {
        let q = <[f64; 6]>::try_from(robot.random_configuration(&mut rng)).unwrap();
        if space.is_valid(&q) {
            free.push(q);
        }
    }
    let problems: Vec<Problem<6>> = free
        .chunks_exact(2)
        .map(|p| Problem {
            start: p[0],
            goal: p[1],
        })
        .collect();
    let model = space.model().clone();
    let planner = RrtConnect {
        settings: RrtConnectSettings::vamp(1.0, PostProcess::shortest()),
    };
    let limits = Limits::new(20_000, Duration::from_secs(3600));
    let mut group = c.benchmark_group("plan_batch_16");
    group.sample_size(20);
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        group.bench_function(format!("threads_{threads}"), |b| {
            b.iter(|| {
                pool.install(|| {
                    black_box(plan_batch(
                        &planner,
                        &model,
                        MotionCheck::CertifiedPath,
                        &problems,
                        &limits,
                        0,
                    ))
                })
            })
        });
    }
    group.finish();
}

fn bench_arm(c: &mut Criterion) {
    let space = arm_space();
    let robot = rotcal6();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let qs: Vec<[f64; 6]> = (0..256)
        .map(|_| <[f64; 6]>::try_from(robot.random_configuration(&mut rng)).unwrap())
        .collect();
    let valid = qs.iter().filter(|q| space.is_valid(q)).count();
    println!("arm check set: {valid}/256 random configurations collision-free");
    let k = Cell::new(0usize);
    c.bench_function("arm_capsules_vs_three_workstations_check", |b| {
        b.iter(|| {
            k.set((k.get() + 1) % qs.len());
            black_box(space.is_valid(&qs[k.get()]))
        })
    });

    let pose = |az: f64| {
        let a = f64::to_radians(az);
        Isometry3::from_parts(
            Translation3::new(0.7 * a.cos(), 0.7 * a.sin(), 0.45),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a)
                * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::PI),
        )
    };
    let (start, goal) = (pose(-75.0), pose(75.0));
    let planner = ImprovedRrt {
        settings: ImprovedRrtSettings::paper(0.3),
    };
    let limits = Limits::new(20000, Duration::from_secs(2));
    let seed = Cell::new(0u64);
    let mut group = c.benchmark_group("arm");
    group.sample_size(30);
    group.bench_function("plan_workstation_to_workstation", |b| {
        b.iter(|| {
            seed.set(seed.get() + 1);
            black_box(
                plan_between_poses(&space, &planner, &start, &goal, &limits, seed.get()).unwrap(),
            )
        })
    });
    group.finish();
}

fn mbm_dir() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/motionbenchmaker");
    if dir.join("ur5/box.json").exists() {
        Some(dir)
    } else {
        println!(
            "skipping MotionBenchMaker benches: {} not found",
            dir.display()
        );
        None
    }
}

fn bench_motionbenchmaker(c: &mut Criterion) {
    let Some(dir) = mbm_dir() else { return };
    // The runner once: every problem, the median of 5 runs per problem (as VAMP's reference).
    let options = MbmOptions {
        repetitions: 5,
        ..MbmOptions::default()
    };
    // Returned paths certified (the default), then sampled checks only (VAMP's kind of check).
    for motion_check in [MotionCheck::CertifiedPath, MotionCheck::Discrete] {
        let options = MbmOptions {
            motion_check,
            ..options
        };
        println!("motion check: {motion_check:?}");
        for robot in ["ur5", "panda"] {
            let reports = run_motionbenchmaker(&dir, robot, &options).unwrap();
            let vamp = vamp_reference(dir.join("vamp_reference_timing.json"), robot).unwrap();
            println!("{}", reports_to_markdown(&reports));
            println!("{}", comparison_to_markdown(&reports, &vamp));
        }
    }

    let ur5 = load_robot(&dir, "ur5").unwrap();
    let scene = |name: &str| MbmScenario::from_file(dir.join("ur5").join(name)).unwrap();
    let thin = scene("bookshelf_thin.json");
    let space = |p: &rotcal::plan::motionbench::MbmProblem| {
        let world = CollisionWorld::new(&p.obstacles().unwrap()).unwrap();
        ArmSpace::<6>::new(ur5.robot.clone(), ur5.model.clone(), world, 0.02).unwrap()
    };
    let fast = space(&thin.problems[0]);
    let mut parry = space(&thin.problems[0]);
    parry.set_sphere_checker(false);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let qs: Vec<[f64; 6]> = (0..256)
        .map(|_| <[f64; 6]>::try_from(ur5.robot.random_configuration(&mut rng)).unwrap())
        .collect();
    let valid = qs.iter().filter(|q| fast.is_valid(q)).count();
    println!("UR5 bookshelf_thin #1 check set: {valid}/256 random configurations collision-free");
    let k = Cell::new(0usize);
    for (name, s) in [
        ("ur5_spheres_bookshelf_thin_check", &fast),
        ("ur5_spheres_bookshelf_thin_check_parry", &parry),
    ] {
        c.bench_function(name, |b| {
            b.iter(|| {
                k.set((k.get() + 1) % qs.len());
                black_box(s.is_valid(&qs[k.get()]))
            })
        });
    }
    // Collision-free configurations (every test runs to the end), one at a time against four
    // at once in the lanes (`states_valid`, the sampled motion check's unit): the per-state
    // cost of the lanes is the `lanes4` time / 4.
    let free: Vec<[f64; 6]> = qs.iter().filter(|q| fast.is_valid(q)).copied().collect();
    let groups: Vec<&[[f64; 6]]> = free.chunks_exact(4).collect();
    let mut group = c.benchmark_group("ur5_spheres_bookshelf_thin_free");
    group.bench_function("one_state", |b| {
        b.iter(|| {
            k.set((k.get() + 1) % free.len());
            black_box(fast.is_valid(&free[k.get()]))
        })
    });
    group.bench_function("lanes4_four_states", |b| {
        b.iter(|| {
            k.set((k.get() + 1) % groups.len());
            black_box(fast.states_valid(groups[k.get()]))
        })
    });
    group.finish();

    // One plan (RRT-Connect with VAMP's options + the shortest post-processing), the box
    // problems in turn with their runner seeds.
    let boxes = scene("box.json");
    let mut cases: Vec<_> = boxes
        .problems
        .iter()
        .map(|p| {
            let q = |v: &[f64]| <[f64; 6]>::try_from(v).unwrap();
            (
                space(p),
                Problem {
                    start: q(&p.start),
                    goal: q(&p.goal),
                },
            )
        })
        .collect();
    let planner = RrtConnect {
        settings: RrtConnectSettings::vamp(1.0, PostProcess::shortest()),
    };
    let limits = Limits::new(200_000, Duration::from_secs(2));
    // One certified edge: the segments of the sampled-check paths of the first 10 box
    // problems, in turn.
    let segments: Vec<(usize, [f64; 6], [f64; 6])> = cases
        .iter_mut()
        .take(10)
        .enumerate()
        .flat_map(|(i, (s, p))| {
            s.set_motion_check(MotionCheck::Discrete);
            let path = planner.solve(s, p, &limits, i as u64).unwrap().path;
            s.set_motion_check(MotionCheck::CertifiedPath);
            path.windows(2).map(|w| (i, w[0], w[1])).collect::<Vec<_>>()
        })
        .collect();
    let k = Cell::new(0usize);
    c.bench_function("ur5_box_certified_edge", |b| {
        b.iter(|| {
            k.set((k.get() + 1) % segments.len());
            let (i, a, e) = &segments[k.get()];
            black_box(cases[*i].0.certify_motion(a, e))
        })
    });
    let mut group = c.benchmark_group("mbm");
    group.sample_size(50);
    group.bench_function("ur5_box_plan_rrtc_shortest", |b| {
        b.iter(|| {
            k.set((k.get() + 1) % cases.len());
            let (s, p) = &cases[k.get()];
            black_box(planner.solve(s, p, &limits, k.get() as u64).unwrap())
        })
    });
    group.finish();
}

criterion_group!(
    benches,
    bench_maps,
    bench_arm,
    bench_plan_batch,
    bench_motionbenchmaker
);
criterion_main!(benches);
