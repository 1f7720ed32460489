//! Dynamics benches on 6-DOF arms: RNEA, mass matrix (CRBA), ABA, Cholesky forward dynamics
//! and the Coriolis matrix on `rotcal6` and on a UR5-like arm (UR5 standard D-H table and link
//! masses), and 10 s of 1 kHz computed-torque closed-loop simulation on `rotcal6`.
//! Targets (issue 3): RNEA ≤ 300 ns, CRBA ≤ 300 ns, ABA ≤ 500 ns, simulation ≤ 20 ms.
//!
//! Run with `cargo bench --bench dynamics`.

use std::f64::consts::{FRAC_PI_2, TAU};
use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{Isometry3, Vector3};
use rotcal_core::control::ComputedTorque;
use rotcal_core::model::dh::{DhConvention, DhRow, DhTable};
use rotcal_core::simulation::{simulate, Integrator, JointTrajectory, SimulationOptions};
use rotcal_core::{robots, Inertia, JointLimits, Robot};

/// A UR5-like arm: the UR5's standard D-H table, link masses and centres of mass, with
/// cylinder-like inertias.
fn ur5_like() -> Robot {
    let limits = JointLimits {
        lower: -TAU,
        upper: TAU,
        velocity: 3.15,
        effort: 150.0,
    };
    // (a, alpha, d, mass, com, [ixx, iyy, izz])
    let rows = [
        (
            0.0,
            FRAC_PI_2,
            0.089159,
            3.7,
            [0.0, -0.02561, 0.00193],
            [0.0103, 0.0103, 0.0067],
        ),
        (
            -0.425,
            0.0,
            0.0,
            8.393,
            [0.2125, 0.0, 0.11336],
            [0.0151, 0.2269, 0.2269],
        ),
        (
            -0.39225,
            0.0,
            0.0,
            2.275,
            [0.15, 0.0, 0.0265],
            [0.0041, 0.0494, 0.0494],
        ),
        (
            0.0,
            FRAC_PI_2,
            0.10915,
            1.219,
            [0.0, -0.0018, 0.01634],
            [0.0022, 0.0022, 0.0022],
        ),
        (
            0.0,
            -FRAC_PI_2,
            0.09465,
            1.219,
            [0.0, 0.0018, 0.01634],
            [0.0022, 0.0022, 0.0022],
        ),
        (
            0.0,
            0.0,
            0.0823,
            0.1879,
            [0.0, 0.0, -0.001159],
            [0.0001, 0.0001, 0.0001],
        ),
    ];
    let rows = rows
        .iter()
        .enumerate()
        .map(|(k, &(a, alpha, d, mass, com, [ixx, iyy, izz]))| {
            let mut row = DhRow::revolute(format!("joint_{}", k + 1), a, alpha, d, 0.0, limits);
            row.inertia = Some(
                Inertia::from_components(mass, Vector3::from(com), [ixx, iyy, izz, 0.0, 0.0, 0.0])
                    .expect("valid UR5-like inertia"),
            );
            row
        })
        .collect();
    DhTable {
        name: "ur5-like".into(),
        convention: DhConvention::Standard,
        rows,
        base: Isometry3::identity(),
        tool: Isometry3::identity(),
        base_inertia: None,
        base_collision: Vec::new(),
    }
    .to_robot()
    .expect("the UR5-like table compiles")
}

fn bench_robot(c: &mut Criterion, robot: &Robot) {
    let mut data = robot.dynamics_data();
    let opts = rotcal_core::DynamicsOptions::default();
    let q = [0.3, -0.8, 0.9, -0.4, 0.6, 0.2];
    let v = [0.5, -0.3, 0.4, 1.0, -0.8, 1.2];
    let a = [0.2, 0.1, -0.3, 0.5, 0.4, -0.6];
    let tau = robot.rnea(&q, &v, &a, &opts, &mut data).unwrap().to_vec();
    let name = robot.name().to_string();
    c.bench_function(&format!("rnea/{name}"), |b| {
        b.iter(|| {
            black_box(
                robot
                    .rnea(
                        black_box(&q),
                        black_box(&v),
                        black_box(&a),
                        &opts,
                        &mut data,
                    )
                    .unwrap()[0],
            )
        })
    });
    c.bench_function(&format!("crba/{name}"), |b| {
        b.iter(|| black_box(robot.mass_matrix(black_box(&q), &opts, &mut data).unwrap()[(0, 0)]))
    });
    c.bench_function(&format!("aba/{name}"), |b| {
        b.iter(|| {
            black_box(
                robot
                    .aba(
                        black_box(&q),
                        black_box(&v),
                        black_box(&tau),
                        &opts,
                        &mut data,
                    )
                    .unwrap()[0],
            )
        })
    });
    c.bench_function(&format!("fd_cholesky/{name}"), |b| {
        b.iter(|| {
            black_box(
                robot
                    .forward_dynamics(
                        black_box(&q),
                        black_box(&v),
                        black_box(&tau),
                        &opts,
                        &mut data,
                    )
                    .unwrap()[0],
            )
        })
    });
    c.bench_function(&format!("coriolis_matrix/{name}"), |b| {
        b.iter(|| {
            black_box(
                robot
                    .coriolis_matrix(black_box(&q), black_box(&v), &opts, &mut data)
                    .unwrap()[(0, 0)],
            )
        })
    });
}

/// 10 s of computed-torque tracking at 1 kHz through 11 waypoints.
fn bench_simulation(c: &mut Criterion) {
    let robot = robots::rotcal6();
    let plant = rotcal_core::DynamicsOptions::default();
    let times: Vec<f64> = (0..11).map(f64::from).collect();
    let positions: Vec<f64> = (0..66).map(|k| 0.3 * (0.7 * f64::from(k)).sin()).collect();
    let reference = JointTrajectory::from_samples(&times, &positions, 6).unwrap();
    let limits: Vec<f64> = robot.joints().iter().map(|j| j.limits.effort).collect();
    let mut ctc =
        ComputedTorque::new(robot.clone(), vec![400.0; 6], vec![40.0; 6], limits).unwrap();
    let mut group = c.benchmark_group("simulate_ctc_10s");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(4));
    for (name, integrator) in [
        ("rk4", Integrator::Rk4),
        ("semi_implicit_euler", Integrator::SemiImplicitEuler),
    ] {
        let options = SimulationOptions {
            integrator,
            ..SimulationOptions::default()
        };
        group.bench_function(name, |b| {
            b.iter(|| {
                let run = simulate(&robot, &plant, &mut ctc, &reference, &options).unwrap();
                black_box(run.samples())
            })
        });
    }
    group.finish();
}

fn dynamics(c: &mut Criterion) {
    bench_robot(c, &robots::rotcal6());
    bench_robot(c, &ur5_like());
    bench_simulation(c);
}

criterion_group!(benches, dynamics);
criterion_main!(benches);
