//! Time-optimal time parameterization benches on `rotcal6`: a five-waypoint path on a
//! 200-sample grid, with torque limits through the dynamics (target, issue 3: ≤ 50 ms) and with
//! velocity and acceleration limits only.
//!
//! Run with `cargo bench --bench timing`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use rotcal_core::robots;
use rotcal_plan::timing::{
    time_optimal, time_optimal_kinematic, JointPath, KinematicLimits, TimingOptions,
};

fn bench_timing(c: &mut Criterion) {
    let robot = robots::rotcal6();
    let opts = rotcal_core::DynamicsOptions::default();
    let waypoints = [
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.6, 0.5, -0.3, 1.0, 0.6, -0.5],
        [1.2, -0.2, 0.5, -0.5, 1.2, 0.8],
        [0.3, 0.8, 0.2, 0.4, -0.6, 1.5],
        [-0.5, 0.3, -0.4, -1.0, 0.3, 0.0],
    ];
    let path = JointPath::through_waypoints(waypoints.as_flattened(), 6).unwrap();
    let limits =
        KinematicLimits::from_robot(&robot, vec![10.0, 10.0, 12.0, 20.0, 20.0, 30.0]).unwrap();
    let torque = [120.0, 120.0, 60.0, 20.0, 20.0, 12.0];
    let options = TimingOptions {
        samples: 200,
        ..TimingOptions::default()
    };

    let mut group = c.benchmark_group("timing");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(5));
    group.bench_function("rotcal6_200_samples_torque", |b| {
        b.iter(|| {
            time_optimal(black_box(&path), &limits, &torque, &robot, &opts, &options)
                .unwrap()
                .duration()
        })
    });
    group.bench_function("rotcal6_200_samples_kinematic", |b| {
        b.iter(|| {
            time_optimal_kinematic(black_box(&path), &limits, &options)
                .unwrap()
                .duration()
        })
    });
    group.finish();
}

criterion_group!(benches, bench_timing);
criterion_main!(benches);
