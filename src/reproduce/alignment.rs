//! Report section: multi-station shaft-to-hole alignment (paper §4.3, Tables 8 and 9,
//! Figure 13): a coarse step from the global camera, then fine steps from the eye-in-hand
//! camera, on rotcal6 with small true D-H errors.

use std::fmt::Write as _;
use std::path::Path;

use rotcal_calib::alignment::{
    align, repeat_alignment, AlignmentCell, AlignmentOptions, CellOptions, Deviation,
    DeviationStats,
};
use serde_json::json;

use super::figures::{line_plot, Series};
use super::{ReproduceOptions, Section};

/// The paper's Table 8 (hole 1): Δα, Δβ, Δγ (°), ΔX, ΔY, ΔZ (mm) per step.
const PAPER_TABLE8: [[f64; 6]; 5] = [
    [-23.85, 4.43, 30.88, -211.52, -210.28, 1235.89],
    [-1.44, 0.25, 1.55, -21.22, -19.88, 55.55],
    [-0.15, 0.08, 0.09, -1.58, -1.15, 2.11],
    [0.08, -0.06, 0.01, 0.22, 0.33, 0.08],
    [-0.05, -0.05, 0.01, 0.22, -0.08, -0.03],
];

/// The paper's Table 9: mean, maximum, standard deviation of |Δ| over 50 runs on hole 1.
const PAPER_TABLE9: [(&str, [f64; 6]); 3] = [
    ("mean", [0.03, 0.03, 0.005, 0.055, 0.055, 0.05]),
    ("maximum", [0.05, 0.07, 0.02, 0.21, 0.18, 0.15]),
    ("std", [0.012, 0.012, 0.005, 0.055, 0.048, 0.042]),
];

fn row(d: &Deviation) -> [f64; 6] {
    [d.alpha_deg, d.beta_deg, d.gamma_deg, d.x_mm, d.y_mm, d.z_mm]
}

fn cells(v: &[f64; 6]) -> String {
    v.iter()
        .map(|x| format!("{x:.3}"))
        .collect::<Vec<_>>()
        .join(" | ")
}

/// Runs one alignment per station and the repeated alignment of hole 1.
pub(crate) fn run(options: &ReproduceOptions) -> Result<Section, String> {
    let cell_options = CellOptions {
        seed: options.seed,
        ..CellOptions::default()
    };
    let cell = AlignmentCell::paper(&cell_options).map_err(|e| format!("alignment cell: {e}"))?;
    let settings = AlignmentOptions::default();
    let runs = options
        .trials
        .unwrap_or(if options.quick { 10 } else { 50 });
    let mut md = String::new();
    let _ = writeln!(
        md,
        "## Table 8: pose deviation during the alignment of hole 1\n"
    );
    let _ = writeln!(
        md,
        "rotcal6 with seeded true D-H errors (σ {:.1} mm, {:.2}°) moves with its nominal model; three holes ({:.2}, \
         {:.2}, {:.2} mm for a {:.2} mm shaft) with axes vertical, at 43° and horizontal; the global camera (5 mm lens) \
         1.1–1.6 m away gives the coarse step, the eye-in-hand camera (9 mm lens) the fine steps (gain {:.2}), \
         {:.1} px pixel noise, small residual hand–eye and global-camera calibration errors.\n",
        cell_options.length_error * 1e3,
        cell_options.angle_error.to_degrees(),
        10.01,
        10.18,
        10.95,
        cell_options.shaft_diameter * 1e3,
        settings.gain,
        cell_options.pixel_noise
    );
    let first = align(
        &cell,
        0,
        &cell.start_configuration(options.seed),
        &settings,
        options.seed,
    )
    .map_err(|e| e.to_string())?;
    let _ = writeln!(
        md,
        "| step | Δα / ° | Δβ / ° | Δγ / ° | ΔX / mm | ΔY / mm | ΔZ / mm | paper (same columns) |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|");
    for (k, d) in first.steps.iter().enumerate() {
        let paper = PAPER_TABLE8.get(k).map_or("–".to_string(), cells);
        let _ = writeln!(md, "| {k} | {} | {paper} |", cells(&row(d)));
    }
    let mut stations = Vec::new();
    for st in 0..3 {
        let r = align(
            &cell,
            st,
            &cell.start_configuration(options.seed + 1),
            &settings,
            options.seed + 1,
        )
        .map_err(|e| e.to_string())?;
        let _ = writeln!(
            md,
            "{}Hole {}: {} steps, final {:.3}° and {:.3} mm.",
            if st == 0 { "\n" } else { "" },
            st + 1,
            r.steps.len(),
            r.last().angle_deg,
            r.last().distance_mm
        );
        stations.push(r);
    }
    let _ = writeln!(
        md,
        "\nThe paper's hole 2 and 3 results: 0.06° / 0.11 mm and 0.03° / 0.11 mm.\n"
    );

    let stats = repeat_alignment(&cell, 0, runs, &settings, options.seed * 1000)
        .map_err(|e| e.to_string())?;
    let _ = writeln!(
        md,
        "## Table 9: {runs} repeated alignments of hole 1 (absolute final deviations)\n"
    );
    let _ = writeln!(
        md,
        "| | Δα / ° | Δβ / ° | Δγ / ° | ΔX / mm | ΔY / mm | ΔZ / mm | paper |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|");
    for ((name, ours), (_, paper)) in [
        ("mean", stats.mean),
        ("maximum", stats.max),
        ("std", stats.std),
    ]
    .iter()
    .zip(PAPER_TABLE9)
    {
        let _ = writeln!(md, "| {name} | {} | {} |", cells(ours), cells(&paper));
    }
    let _ = writeln!(
        md,
        "\nMean total error {:.3}° and {:.3} mm over {runs} runs; the paper: angular error below 0.06°, positional \
         below 0.20 mm. Figure: `figure13_alignment.svg`.\n",
        stats.mean_angle_deg, stats.mean_distance_mm
    );
    let _ = writeln!(
        md,
        "Outcome against the tolerances ({:.3} mm, {:.3}°), verified by an independent touch-off: {} converged, {} \
         stopped with the estimated remaining error, {} failed; {} runs are truly within the tolerances.\n",
        settings.translation_tolerance * 1e3,
        settings.rotation_tolerance.to_degrees(),
        stats.converged,
        stats.stopped,
        stats.failed,
        stats.within_tolerance
    );
    let clearances = [0.01, 0.02, 0.03, 0.05, 0.1, 0.2, 0.5];
    let rates = stats.insertion_rate_vs_clearance(&clearances);
    let _ = writeln!(
        md,
        "Insertion into hole 1 ({:.2} mm shaft, {:.3} mm radial clearance, {:.0} mm deep): {:.0} % of the runs. \
         Insertion rate against radial clearance (the same final poses):\n",
        cell_options.shaft_diameter * 1e3,
        (cell.stations[0].diameter - cell_options.shaft_diameter) * 0.5e3,
        cell_options.insertion_depth * 1e3,
        100.0 * stats.insertion_rate
    );
    let _ = writeln!(
        md,
        "| radial clearance / mm | {} |",
        clearances.map(|c| format!("{c:.2}")).join(" | ")
    );
    let _ = writeln!(md, "|---|{}", "---|".repeat(clearances.len()));
    let _ = writeln!(
        md,
        "| insertion rate | {} |\n",
        rates
            .iter()
            .map(|r| format!("{:.0} %", 100.0 * r))
            .collect::<Vec<_>>()
            .join(" | ")
    );
    write_figure(&options.out.join("figure13_alignment.svg"), &stats)?;
    Ok(Section {
        name: "alignment",
        markdown: md,
        json: json!({"table8": first, "stations": stations, "table9": {
            "runs": stats.runs, "mean": stats.mean, "max": stats.max, "std": stats.std,
            "mean_angle_deg": stats.mean_angle_deg, "mean_distance_mm": stats.mean_distance_mm,
            "converged": stats.converged, "stopped": stats.stopped, "failed": stats.failed,
            "within_tolerance": stats.within_tolerance, "insertion_rate": stats.insertion_rate},
            "insertion_rate_vs_clearance": {"clearance_mm": clearances, "rate": rates}}),
    })
}

/// Figure 13: the final angle and position deviations of each repeated run.
fn write_figure(path: &Path, stats: &DeviationStats) -> Result<(), String> {
    let axis = |f: fn(&Deviation) -> f64| -> Vec<(f64, f64)> {
        stats
            .all
            .iter()
            .enumerate()
            .map(|(k, r)| ((k + 1) as f64, f(r.last())))
            .collect()
    };
    line_plot(
        path,
        "Figure 13: final deviations of the repeated alignments",
        "run",
        "deviation / ° (angles), mm (positions)",
        &[
            Series {
                name: "Δα / °",
                points: axis(|d| d.alpha_deg),
            },
            Series {
                name: "Δβ / °",
                points: axis(|d| d.beta_deg),
            },
            Series {
                name: "Δγ / °",
                points: axis(|d| d.gamma_deg),
            },
            Series {
                name: "ΔX / mm",
                points: axis(|d| d.x_mm),
            },
            Series {
                name: "ΔY / mm",
                points: axis(|d| d.y_mm),
            },
            Series {
                name: "ΔZ / mm",
                points: axis(|d| d.z_mm),
            },
        ],
    )
}
