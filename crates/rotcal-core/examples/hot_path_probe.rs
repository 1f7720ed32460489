//! A fixed-count probe of the hot paths on rotcal6 (a robot without mimic joints), for
//! instruction counts that do not depend on the machine's load:
//!
//! ```text
//! cargo build --release -p rotcal-core --example hot_path_probe
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null target/release/examples/hot_path_probe rnea 20000
//! ```
//!
//! The first argument names the operation (`none` runs the set-up only), the second the number
//! of calls; (instructions − those of `none`) / calls is the cost per call.

use std::hint::black_box;

use nalgebra::Matrix6xX;
use rotcal_core::kinematics::{ClosedFormIk, IkOptions, NumericIkOptions};
use rotcal_core::{robots, DynamicsOptions, JacobianFrame};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let op = args.get(1).map_or("none", String::as_str);
    let calls: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(20_000);
    let robot = robots::rotcal6();
    let q = [0.3, -0.5, 0.8, 1.1, -0.4, 0.9];
    let (v, a) = (
        [0.2, -0.1, 0.4, 0.3, -0.2, 0.5],
        [1.0, -0.5, 0.3, 0.7, -0.9, 0.2],
    );
    let options = DynamicsOptions::default();
    let mut dd = robot.dynamics_data();
    let mut kd = robot.kinematics_data();
    let mut lanes = robot.kinematics_lanes();
    let batch_q: Vec<f64> = (0..1024 * 6)
        .map(|k| (0.01 * k as f64).sin() * 2.0)
        .collect();
    let mut batch_out = vec![0.0; 1024 * 16];
    let batch_v: Vec<f64> = (0..1024 * 6).map(|k| (0.37 * k as f64).cos()).collect();
    let (mut batch_tau, mut batch_mass) = (vec![0.0; 1024 * 6], vec![0.0; 1024 * 36]);
    let mut jac = Matrix6xX::zeros(robot.dof());
    let ik = ClosedFormIk::new(&robot).unwrap_or_else(|e| panic!("{e}"));
    let target = robot.fk(&q).unwrap_or_else(|e| panic!("{e}"));
    let mut sols = Vec::new();
    let mut numeric = rotcal_core::kinematics::NumericIk::new(&robot);
    let start = [0.25, -0.45, 0.75, 1.05, -0.35, 0.85];
    let numeric_options = NumericIkOptions::default();
    let mut sink = 0.0;
    for k in 0..calls {
        let mut qk = q;
        qk[0] += 1e-9 * k as f64;
        let qk = black_box(&qk);
        sink += match op {
            "none" => Ok(0.0),
            "rnea" => robot.rnea(qk, &v, &a, &options, &mut dd).map(|t| t[0]),
            "crba" => robot.mass_matrix(qk, &options, &mut dd).map(|m| m[(0, 0)]),
            "aba" => robot.aba(qk, &v, &a, &options, &mut dd).map(|t| t[0]),
            "fd" => robot
                .forward_dynamics(qk, &v, &a, &options, &mut dd)
                .map(|t| t[0]),
            "fk" => robot.fk(qk).map(|p| p.translation.x),
            "fk_all" => robot.forward_kinematics(qk, &mut kd).map(|_| 0.0),
            "fk_batch_1024" => robot
                .fk_batch_homogeneous_into(&batch_q, &mut batch_out)
                .map(|_| batch_out[3]),
            "rnea_batch_1024" => robot
                .rnea_batch(&batch_q, &batch_v, &batch_v, &options, &mut batch_tau)
                .map(|_| batch_tau[3]),
            "crba_batch_1024" => robot
                .mass_matrix_batch(&batch_q, &options, &mut batch_mass)
                .map(|_| batch_mass[3]),
            "fd_batch_1024" => robot
                .forward_dynamics_batch(
                    &batch_q,
                    &batch_v,
                    &batch_v,
                    rotcal_core::batch::ForwardMethod::Cholesky,
                    &options,
                    &mut batch_tau,
                )
                .map(|_| batch_tau[3]),
            "aba_batch_1024" => robot
                .forward_dynamics_batch(
                    &batch_q,
                    &batch_v,
                    &batch_v,
                    rotcal_core::batch::ForwardMethod::Aba,
                    &options,
                    &mut batch_tau,
                )
                .map(|_| batch_tau[3]),
            "fk_joints" => robot.forward_kinematics_joints(qk, &mut kd).map(|_| 0.0),
            "fk_joints_lanes" => robot
                .forward_kinematics_joints_lanes([qk, &q, qk, &q], &mut lanes)
                .map(|_| lanes.translation(5)[0].0[0]),
            "jacobian" => robot
                .jacobian_into(qk, JacobianFrame::World, &mut kd, &mut jac)
                .map(|_| jac[(0, 0)]),
            "ik" => ik
                .solve_into(&target, &IkOptions::default(), &mut sols)
                .map(|_| sols.len() as f64),
            "ik_numeric" => numeric
                .solve(&robot, &target, &start, &numeric_options)
                .map(|r| r.q[0]),
            other => panic!("unknown operation {other}"),
        }
        .unwrap_or_else(|e| panic!("{e}"));
    }
    println!("{op} x {calls}: {sink}");
}
