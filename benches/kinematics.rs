//! Kinematics benches: FK, Jacobian, closed-form IK (all solutions), numeric IK, batch FK.
//!
//! Run: `cargo bench --bench kinematics`. Figures are recorded in BENCHMARKS.md.

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use nalgebra::{Isometry3, Matrix6xX};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rotcal::core::kinematics::{ClosedFormIk, IkOptions, NumericIk, NumericIkOptions};
use rotcal::core::model::dh::DhTable;
use rotcal::core::model::urdf::{load_urdf_file, MissingMeshPolicy, UrdfOptions};
use rotcal::core::{robots, JacobianFrame, Robot};

/// A robot of ../shared when present: `path` below `robots/`, tip frame `tip`.
fn shared_robot(path: &str, tip: &str) -> Option<Robot> {
    let robots = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/robots");
    let options = UrdfOptions {
        missing_meshes: MissingMeshPolicy::Skip,
        tip: Some(tip.into()),
        ..UrdfOptions::default()
    };
    load_urdf_file(robots.join(path), &options)
        .ok()
        .map(|l| l.robot)
}

/// The UR5 from ../shared when present (a 6-DOF chain without a spherical wrist).
fn ur5() -> Option<Robot> {
    shared_robot(
        "example-robot-data/robots/ur_description/urdf/ur5_robot.urdf",
        "tool0",
    )
}

/// The KUKA KR16-2 from ../shared when present (a spherical wrist, rounded URDF origins).
fn kr16() -> Option<Robot> {
    shared_robot("kuka_kr16_support/urdf/kr16_2.urdf", "tool0")
}

/// A robot from standard D-H rows `(a, alpha_deg, d)`, joint limits ±170°.
fn standard_dh(name: &str, rows: &[(f64, f64, f64)]) -> Robot {
    let mut text = format!("name = \"{name}\"\nconvention = \"standard\"\n");
    for (i, (a, alpha, d)) in rows.iter().enumerate() {
        text += &format!(
            "[[joints]]\nname = \"j{}\"\na = {a:?}\nalpha_deg = {alpha:?}\nd = {d:?}\nlower_deg = -170.0\nupper_deg = 170.0\n",
            i + 1
        );
    }
    DhTable::from_toml_str(&text, name)
        .unwrap()
        .to_robot()
        .unwrap()
}

/// Synthetic arms of the families solved through a quartic or added with them (the arms of
/// `crates/rotcal-core/tests/analytic_ik_families.rs`): a spherical wrist with skew axes 2
/// and 3 (subproblem 5), axes 2 ∥ 3 ∥ 4 with an offset wrist (subproblem 6), and axes
/// 1 ∥ 2 ∥ 3 with axes 5 and 6 meeting.
fn new_family_arms() -> [(&'static str, Robot); 3] {
    [
        (
            "skew positioning (SP5)",
            standard_dh(
                "skew_positioning",
                &[
                    (0.1, 80.0, 0.3),
                    (0.4, 60.0, 0.05),
                    (0.08, 90.0, 0.02),
                    (0.0, -90.0, 0.35),
                    (0.0, 90.0, 0.0),
                    (0.0, 0.0, 0.08),
                ],
            ),
        ),
        (
            "offset wrist (SP6)",
            standard_dh(
                "offset_wrist",
                &[
                    (0.0, 90.0, 0.16),
                    (-0.425, 0.0, 0.0),
                    (-0.39, 0.0, 0.0),
                    (0.0, 90.0, 0.13),
                    (0.05, -90.0, 0.1),
                    (0.0, 0.0, 0.1),
                ],
            ),
        ),
        (
            "planar shoulder",
            standard_dh(
                "planar_shoulder",
                &[
                    (0.3, 0.0, 0.4),
                    (0.25, 0.0, 0.0),
                    (0.1, 90.0, 0.05),
                    (0.05, -90.0, 0.3),
                    (0.0, 90.0, 0.1),
                    (0.0, 0.0, 0.08),
                ],
            ),
        ),
    ]
}

/// Inputs cycled through per bench: a power of two, so the next index is a mask (a `%` by a
/// runtime length costs an integer division, about 10 ns, which is not the code under test).
const SAMPLES: usize = 64;

fn configurations(robot: &Robot, n: usize) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    (0..n)
        .map(|_| robot.random_configuration(&mut rng))
        .collect()
}

fn bench_fk_jacobian(c: &mut Criterion) {
    let robot = robots::rotcal6();
    let qs = configurations(&robot, SAMPLES);
    let mut i = 0;
    c.bench_function("fk rotcal6 (TCP)", |b| {
        b.iter(|| {
            i = (i + 1) & (SAMPLES - 1);
            black_box(robot.fk(black_box(&qs[i])).unwrap())
        })
    });
    let mut data = robot.kinematics_data();
    let mut jac = Matrix6xX::zeros(robot.dof());
    c.bench_function("jacobian rotcal6 (TCP, world)", |b| {
        b.iter(|| {
            i = (i + 1) & (SAMPLES - 1);
            robot
                .jacobian_into(black_box(&qs[i]), JacobianFrame::World, &mut data, &mut jac)
                .unwrap();
            black_box(jac[(0, 0)])
        })
    });
    c.bench_function("fk all frames rotcal6", |b| {
        b.iter(|| {
            i = (i + 1) & (SAMPLES - 1);
            robot
                .forward_kinematics(black_box(&qs[i]), &mut data)
                .unwrap();
        })
    });
    let batch: Vec<f64> = configurations(&robot, 10_000).concat();
    let mut out = vec![Isometry3::identity(); 10_000];
    c.bench_function("fk_batch rotcal6 x10000", |b| {
        b.iter(|| robot.fk_batch_into(black_box(&batch), &mut out).unwrap())
    });
}

/// Closed-form IK, all solutions within the limits, of the poses of random configurations.
fn bench_analytic(c: &mut Criterion, name: &str, robot: &Robot) {
    let ik = ClosedFormIk::new(robot).unwrap();
    let targets: Vec<Isometry3<f64>> = configurations(robot, SAMPLES)
        .iter()
        .map(|q| robot.fk(q).unwrap())
        .collect();
    let mut sols = Vec::with_capacity(16);
    let options = IkOptions::default();
    let mut i = 0;
    c.bench_function(&format!("analytic ik {name} (all solutions)"), |b| {
        b.iter(|| {
            i = (i + 1) & (SAMPLES - 1);
            ik.solve_into(black_box(&targets[i]), &options, &mut sols)
                .unwrap();
            black_box(sols.len())
        })
    });
}

fn bench_ik(c: &mut Criterion) {
    let robot = robots::rotcal6();
    bench_analytic(c, "rotcal6", &robot);
    for (name, arm) in [("ur5", ur5()), ("kr16", kr16())] {
        if let Some(arm) = arm {
            bench_analytic(c, name, &arm);
        }
    }
    for (name, arm) in new_family_arms() {
        bench_analytic(c, name, &arm);
    }
    let targets: Vec<Isometry3<f64>> = configurations(&robot, SAMPLES)
        .iter()
        .map(|q| robot.fk(q).unwrap())
        .collect();
    let mut i = 0;
    let mut solver = NumericIk::new(&robot);
    let start = robot.neutral();
    let numeric = NumericIkOptions::default();
    c.bench_function("numeric ik rotcal6 (from neutral)", |b| {
        b.iter_batched(
            || {
                i = (i + 1) & (SAMPLES - 1);
                targets[i]
            },
            |t| black_box(solver.solve(&robot, &t, &start, &numeric).unwrap()),
            BatchSize::SmallInput,
        )
    });
    if let Some(ur5) = ur5() {
        let targets: Vec<Isometry3<f64>> = configurations(&ur5, SAMPLES)
            .iter()
            .map(|q| ur5.fk(q).unwrap())
            .collect();
        let mut solver = NumericIk::new(&ur5);
        let start = ur5.neutral();
        c.bench_function("numeric ik ur5 (from neutral)", |b| {
            b.iter_batched(
                || {
                    i = (i + 1) & (SAMPLES - 1);
                    targets[i]
                },
                |t| black_box(solver.solve(&ur5, &t, &start, &numeric).unwrap()),
                BatchSize::SmallInput,
            )
        });
    }
}

criterion_group!(benches, bench_fk_jacobian, bench_ik);
criterion_main!(benches);
