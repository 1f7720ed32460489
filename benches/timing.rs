//! Time-optimal time parameterization benches on `rotcal6`: a five-waypoint path with torque
//! limits through the dynamics (target, issue 3: ≤ 50 ms at 200 samples) and with velocity and
//! acceleration limits only; the reachability solver (default) against the cone program on the
//! same grid at 100 … 800 samples (issue 15), and the default with the dense check.
//!
//! Run with `cargo bench --bench timing -- --warm-up-time 1 --measurement-time 3`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use rotcal_core::robots;
use rotcal_plan::timing::{
    time_optimal, time_optimal_kinematic, JointPath, KinematicLimits, TimingMethod, TimingOptions,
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

    let torque_limited = |options: &TimingOptions| {
        time_optimal(black_box(&path), &limits, &torque, &robot, &opts, options)
            .unwrap()
            .duration()
    };

    let mut group = c.benchmark_group("timing");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(5));
    for samples in [100, 400, 800] {
        for (name, method) in [
            ("reachability", TimingMethod::Reachability),
            ("socp", TimingMethod::Socp),
        ] {
            let options = TimingOptions {
                samples,
                method,
                refine: false,
                ..TimingOptions::default()
            };
            group.bench_with_input(
                BenchmarkId::new(format!("rotcal6_torque_{name}"), samples),
                &options,
                |b, options| b.iter(|| torque_limited(options)),
            );
            group.bench_with_input(
                BenchmarkId::new(format!("rotcal6_kinematic_{name}"), samples),
                &options,
                |b, options| {
                    b.iter(|| {
                        time_optimal_kinematic(black_box(&path), &limits, options)
                            .unwrap()
                            .duration()
                    })
                },
            );
        }
    }
    let options = TimingOptions {
        samples: 200,
        ..TimingOptions::default()
    };
    group.bench_function("rotcal6_200_samples_torque_dense_check", |b| {
        b.iter(|| torque_limited(&options))
    });
    group.finish();
}

criterion_group!(benches, bench_timing);
criterion_main!(benches);
