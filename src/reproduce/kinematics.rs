//! Report section: the paper's D-H model (Table 1) and the kinematics checks on rotcal6.

use std::fmt::Write as _;
use std::time::Instant;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rotcal_core::kinematics::{ClosedFormIk, IkOptions, NumericIk, NumericIkOptions};
use rotcal_core::math::{pose_distance, wrap_angle};
use rotcal_core::robots;
use serde_json::json;

use super::{ReproduceOptions, Section};

/// Table 1 as the model holds it, then closed-form and numeric IK round trips on random
/// configurations within the joint limits.
pub(crate) fn run(options: &ReproduceOptions) -> Result<Section, String> {
    let table = robots::rotcal6_table();
    let robot = robots::rotcal6();
    let trials = options
        .trials
        .unwrap_or(if options.quick { 2_000 } else { 20_000 });
    let mut md = String::new();
    let _ = writeln!(md, "## Table 1: modified D-H parameters of rotcal6\n");
    let _ = writeln!(md, "| joint | a(i-1) / m | alpha(i-1) / ° | d(i) / m | theta offset / ° | range / ° | paper range / ° |");
    let _ = writeln!(md, "|---|---|---|---|---|---|---|");
    let paper_range = [180.0, 145.0, 110.0, 320.0, 200.0, 360.0];
    let mut rows = Vec::new();
    for (i, r) in table.rows.iter().enumerate() {
        let range = (r.limits.upper - r.limits.lower).to_degrees();
        let _ = writeln!(
            md,
            "| {} | {:.3} | {:.1} | {:.3} | {:.1} | {:.1} | {:.0} |",
            i + 1,
            r.a,
            r.alpha.to_degrees(),
            r.d,
            r.theta_offset.to_degrees(),
            range,
            paper_range[i]
        );
        rows.push(
            json!({"a": r.a, "alpha": r.alpha, "d": r.d, "theta_offset": r.theta_offset,
                          "lower": r.limits.lower, "upper": r.limits.upper}),
        );
    }
    let _ = writeln!(
        md,
        "\nThe paper gives the structure and the total joint ranges; the lengths are rotcal's choice \
         (about 1.1 m working radius, as the paper's arm) and theta_2 carries a -90° offset so that the \
         zero pose is upright (see `data/rotcal6.toml`).\n"
    );

    let ik = ClosedFormIk::new(&robot).map_err(|e| e.to_string())?;
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    let mut counts = [0usize; 9];
    let (mut worst_p, mut worst_r) = (0.0f64, 0.0f64);
    let mut found_generating = 0;
    let mut sols = Vec::with_capacity(16);
    let mut numeric = NumericIk::new(&robot);
    let numeric_options = NumericIkOptions {
        seed: options.seed,
        ..NumericIkOptions::default()
    };
    let mut numeric_solved = 0;
    let mut numeric_times = Vec::with_capacity(trials);
    let start = robot.neutral();
    let t0 = Instant::now();
    for _ in 0..trials {
        let q = robot.random_configuration(&mut rng);
        let target = robot.fk(&q).map_err(|e| e.to_string())?;
        ik.solve_into(&target, &IkOptions::default(), &mut sols)
            .map_err(|e| e.to_string())?;
        counts[sols.len().min(8)] += 1;
        for s in &sols {
            let (dp, dr) = pose_distance(&robot.fk(&s.q).map_err(|e| e.to_string())?, &target);
            worst_p = worst_p.max(dp);
            worst_r = worst_r.max(dr);
        }
        if sols.iter().any(|s| {
            s.q.iter()
                .zip(&q)
                .all(|(a, b)| wrap_angle(a - b).abs() < 1e-7)
        }) {
            found_generating += 1;
        }
        let t = Instant::now();
        let r = numeric
            .solve(&robot, &target, &start, &numeric_options)
            .map_err(|e| e.to_string())?;
        numeric_times.push(t.elapsed().as_secs_f64());
        if r.solved() {
            numeric_solved += 1;
        }
    }
    let elapsed = t0.elapsed().as_secs_f64();
    numeric_times.sort_by(f64::total_cmp);
    let median_us = numeric_times[numeric_times.len() / 2] * 1e6;
    let _ = writeln!(
        md,
        "## Kinematics checks on rotcal6 ({trials} random configurations within the limits)\n"
    );
    let _ = writeln!(md, "| check | result |");
    let _ = writeln!(md, "|---|---|");
    let _ = writeln!(md, "| closed-form IK: worst position / rotation error over all solutions | {worst_p:.2e} m / {worst_r:.2e} rad |");
    let _ = writeln!(md, "| closed-form IK: generating configuration among the solutions | {found_generating} / {trials} |");
    let histogram: Vec<String> = counts
        .iter()
        .enumerate()
        .filter(|(_, c)| **c > 0)
        .map(|(n, c)| format!("{n}: {c}"))
        .collect();
    let _ = writeln!(
        md,
        "| closed-form IK: solutions within limits per pose (count: poses) | {} |",
        histogram.join(", ")
    );
    let _ = writeln!(
        md,
        "| numeric IK (LM, from the neutral pose): solved | {numeric_solved} / {trials} ({:.2} %) |",
        100.0 * numeric_solved as f64 / trials as f64
    );
    let _ = writeln!(md, "| numeric IK: median wall time per solve (indicative; see BENCHMARKS.md) | {median_us:.1} µs |");
    let _ = writeln!(md, "\nSection time: {elapsed:.2} s.");
    Ok(Section {
        name: "kinematics",
        markdown: md,
        json: json!({
            "table1": rows,
            "trials": trials,
            "seed": options.seed,
            "analytic": {"worst_position_error": worst_p, "worst_rotation_error": worst_r,
                          "generating_found": found_generating, "solutions_per_pose": counts},
            "numeric": {"solved": numeric_solved, "median_seconds": median_us * 1e-6},
        }),
    })
}
