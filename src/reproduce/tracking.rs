//! Report section: computed-torque control against PID (paper §4.2, Figures 9–12, Table 7).

use std::fmt::Write as _;
use std::path::Path;

use rotcal_core::simulation::TrackingExperiment;
use serde_json::json;

use super::figures::{line_plot, Series};
use super::{ReproduceOptions, Section};
use crate::mcap_log::McapLog;

/// The paper's Table 7: joint errors at the target (1e-5 rad), ours (CTC) and PID.
const PAPER_TABLE7: [(f64, f64, f64); 6] = [
    (4.412, 6.356, 44.06),
    (2.445, 4.625, 89.16),
    (2.824, 4.787, 69.51),
    (5.012, 6.312, 25.94),
    (5.995, 8.879, 48.11),
    (0.0, 0.0, 0.0),
];

/// Runs the CTC-versus-PID experiment, writes the time series (`tracking.csv`, every 10 ms:
/// desired, CTC and PID joint angles and velocities) and the Table 7 section.
pub(crate) fn run(options: &ReproduceOptions, log: &mut McapLog) -> Result<Section, String> {
    let experiment = TrackingExperiment {
        seed: options.seed,
        ..TrackingExperiment::default()
    };
    let result = experiment.run().map_err(|e| e.to_string())?;
    let c = &result.comparison;
    let final_red = c.final_reduction_percent();
    let max_red = c.max_reduction_percent();
    let mut md = String::new();
    let _ = writeln!(
        md,
        "## Table 7: joint errors, computed torque (CTC) against PID\n"
    );
    let _ = writeln!(
        md,
        "rotcal6 tracks a 5-waypoint cubic-spline trajectory over {:.0} s (plus {:.1} s settling) at 1 kHz (RK4). \
         Both controllers use a model with link masses and inertias off by ±{:.0} % and a wrong payload \
         ({:.1} kg believed, {:.1} kg real), sensor noise σ = {:.0e} rad / {:.0e} rad/s, and the same nominal \
         closed-loop poles (triple pole at −{:.0} rad/s).\n",
        experiment.times.last().copied().unwrap_or(0.0),
        experiment.settle_time,
        100.0 * experiment.model_mass_error,
        experiment.believed_payload.mass,
        experiment.true_payload.mass,
        experiment.noise_q,
        experiment.noise_v,
        experiment.bandwidth
    );
    let _ = writeln!(
        md,
        "| joint | CTC at target / 1e-5 rad | PID at target / 1e-5 rad | reduction / % | CTC max / 1e-3 rad | PID max / 1e-3 rad | max reduction / % | paper: ours / PID / reduction |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|");
    let mut rows = Vec::new();
    for i in 0..6 {
        let (po, pp, pr) = PAPER_TABLE7[i];
        let _ = writeln!(
            md,
            "| {} | {:.3} | {:.3} | {:.1} | {:.3} | {:.3} | {:.1} | {po:.3} / {pp:.3} / {pr:.2} |",
            i + 1,
            c.candidate.final_error[i] * 1e5,
            c.baseline.final_error[i] * 1e5,
            final_red[i],
            c.candidate.max_error[i] * 1e3,
            c.baseline.max_error[i] * 1e3,
            max_red[i]
        );
        rows.push(json!({
            "joint": i + 1,
            "ctc_final": c.candidate.final_error[i], "pid_final": c.baseline.final_error[i],
            "ctc_max": c.candidate.max_error[i], "pid_max": c.baseline.max_error[i],
            "final_reduction_percent": final_red[i], "max_reduction_percent": max_red[i],
        }));
    }
    let _ = writeln!(
        md,
        "\nPaper, Figure 10: joint 1 maximum error 1.83e-3 rad (CTC) against 3.56e-3 rad (PID), −48.6 %; here \
         {:.3e} against {:.3e} rad ({:.1} %). The paper's reduction column does not follow from its error \
         columns (joint 2: 1 − 2.445/4.625 = 47 %, printed 89.16 %); the reductions here are computed from \
         the errors beside them. The paper states neither its trajectory, gains nor model error, so only \
         the ordering (CTC below PID on every joint) is comparable. Time series: `tracking.csv`.\n",
        c.candidate.max_error[0],
        c.baseline.max_error[0],
        -max_red[0]
    );
    write_series(&options.out.join("tracking.csv"), &result)?;
    write_figures(&options.out, &result)?;
    write_log(log, &result)?;
    let _ = writeln!(
        md,
        "Figures: `figure9_joint1_angle.svg`, `figure10_joint1_error.svg`, `figure11_joint_errors_ctc.svg`, `figure11_joint_errors_pid.svg`, \
         `figure12_joint_velocities.svg`.\n"
    );
    Ok(Section {
        name: "table7",
        markdown: md,
        json: json!({
            "joints": rows,
            "seed": options.seed,
            "ctc_better_on_every_joint": (0..6).all(|i| c.candidate.max_error[i] < c.baseline.max_error[i]),
        }),
    })
}

/// Every 10th sample: time, then per joint desired q, CTC q, PID q, CTC q̇, PID q̇.
fn write_series(
    path: &Path,
    r: &rotcal_core::simulation::TrackingExperimentResult,
) -> Result<(), String> {
    let n = r.ctc.dof();
    let mut s = String::from("time");
    for j in 1..=n {
        let _ = write!(s, ",q{j}_desired,q{j}_ctc,q{j}_pid,v{j}_ctc,v{j}_pid");
    }
    s.push('\n');
    let (mut q, mut v, mut a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for k in (0..r.ctc.samples()).step_by(10) {
        let t = r.ctc.time[k];
        r.trajectory.sample(t, &mut q, &mut v, &mut a);
        let _ = write!(s, "{t:.4}");
        for (j, qd) in q.iter().enumerate() {
            let _ = write!(
                s,
                ",{:.9},{:.9},{:.9},{:.9},{:.9}",
                qd,
                r.ctc.q[k * n + j],
                r.pid.q[k * n + j],
                r.ctc.v[k * n + j],
                r.pid.v[k * n + j]
            );
        }
        s.push('\n');
    }
    std::fs::write(path, s).map_err(|e| format!("{}: {e}", path.display()))
}

/// Figures 9–12: joint 1 angle, joint 1 error, every joint's error, joint velocities.
fn write_figures(
    out: &Path,
    r: &rotcal_core::simulation::TrackingExperimentResult,
) -> Result<(), String> {
    let n = r.ctc.dof();
    let every = |k: usize| k.is_multiple_of(10);
    let column = |series: &[f64], j: usize, scale: f64| -> Vec<(f64, f64)> {
        (0..r.ctc.samples())
            .filter(|k| every(*k))
            .map(|k| (r.ctc.time[k], scale * series[k * n + j]))
            .collect()
    };
    let (mut q, mut v, mut a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let desired: Vec<(f64, f64)> = (0..r.ctc.samples())
        .filter(|k| every(*k))
        .map(|k| {
            r.trajectory.sample(r.ctc.time[k], &mut q, &mut v, &mut a);
            (r.ctc.time[k], q[0])
        })
        .collect();
    line_plot(
        &out.join("figure9_joint1_angle.svg"),
        "Figure 9: joint 1 angle",
        "time / s",
        "angle / rad",
        &[
            Series {
                name: "desired",
                points: desired,
            },
            Series {
                name: "CTC",
                points: column(&r.ctc.q, 0, 1.0),
            },
            Series {
                name: "PID",
                points: column(&r.pid.q, 0, 1.0),
            },
        ],
    )?;
    line_plot(
        &out.join("figure10_joint1_error.svg"),
        "Figure 10: joint 1 tracking error",
        "time / s",
        "error / 1e-3 rad",
        &[
            Series {
                name: "CTC",
                points: column(&r.ctc.error, 0, 1e3),
            },
            Series {
                name: "PID",
                points: column(&r.pid.error, 0, 1e3),
            },
        ],
    )?;
    let ctc_names: Vec<String> = (1..=n).map(|j| format!("CTC joint {j}")).collect();
    let pid_names: Vec<String> = (1..=n).map(|j| format!("PID joint {j}")).collect();
    let ctc_errors: Vec<Series> = (0..n)
        .map(|j| Series {
            name: &ctc_names[j],
            points: column(&r.ctc.error, j, 1e3),
        })
        .collect();
    let pid_errors: Vec<Series> = (0..n)
        .map(|j| Series {
            name: &pid_names[j],
            points: column(&r.pid.error, j, 1e3),
        })
        .collect();
    line_plot(
        &out.join("figure11_joint_errors_ctc.svg"),
        "Figure 11: tracking errors, CTC",
        "time / s",
        "error / 1e-3 rad",
        &ctc_errors,
    )?;
    line_plot(
        &out.join("figure11_joint_errors_pid.svg"),
        "Figure 11: tracking errors, PID",
        "time / s",
        "error / 1e-3 rad",
        &pid_errors,
    )?;
    let velocities: Vec<Series> = (0..n)
        .flat_map(|j| {
            [
                Series {
                    name: &ctc_names[j],
                    points: column(&r.ctc.v, j, 1.0),
                },
                Series {
                    name: &pid_names[j],
                    points: column(&r.pid.v, j, 1.0),
                },
            ]
        })
        .collect();
    line_plot(
        &out.join("figure12_joint_velocities.svg"),
        "Figure 12: joint velocities",
        "time / s",
        "velocity / (rad/s)",
        &velocities,
    )
}

/// The desired, CTC and PID joint states at 100 Hz, the CTC run's link poses at 50 Hz and the
/// robot's scene.
fn write_log(
    log: &mut McapLog,
    r: &rotcal_core::simulation::TrackingExperimentResult,
) -> Result<(), String> {
    let robot = rotcal_core::robots::rotcal6();
    log.closed_loop_runs(
        &robot,
        &r.trajectory,
        &[("ctc", &r.ctc), ("pid", &r.pid)],
        10,
    )
}
