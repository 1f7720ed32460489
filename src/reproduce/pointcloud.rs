//! Report section: point-cloud template matching (paper §3.3, Tables 2–4): feature matching
//! rate, time and success under six conditions, and flat and stacked multi-object
//! positioning, on synthetic depth scenes (`rotcal_calib::pointcloud::experiments`).

use std::fmt::Write as _;

use rotcal_calib::pointcloud::experiments::{
    table2, table3, table4, PositioningOptions, PositioningTable, Table2Options, PAPER_TABLE2,
    PAPER_TABLE3, PAPER_TABLE3_MAX_ERROR_MM, PAPER_TABLE4, PAPER_TABLE4_DEPTH_ERRORS,
};
use serde_json::json;

use super::{ReproduceOptions, Section};

/// Runs Table 2 (`options.trials` scenes per condition, at most 3 with `quick`) and Tables 3
/// and 4 (one layout each).
pub(crate) fn run(options: &ReproduceOptions) -> Result<Section, String> {
    let trials = options.trials.unwrap_or(10);
    let trials = if options.quick {
        trials.min(3)
    } else {
        trials.min(100)
    }
    .max(1);
    let t2 = table2(&Table2Options {
        trials,
        seed: options.seed,
        ..Table2Options::default()
    })
    .map_err(|e| format!("Table 2: {e}"))?;
    let po = PositioningOptions {
        seed: options.seed,
        ..PositioningOptions::default()
    };
    let t3 = table3(&po).map_err(|e| format!("Table 3: {e}"))?;
    let t4 = table4(&po).map_err(|e| format!("Table 4: {e}"))?;

    let mut md = String::new();
    let _ = writeln!(md, "## Table 2: feature point matching rate and time\n");
    let o = &t2.options;
    let _ = writeln!(
        md,
        "Synthetic depth scenes (256 x 200 px, f = 500 px, 0.5 m, camera tilted 35°) of an 80 x 60 x 30 mm block \
         with a bore on a table, {trials} seeded scenes per row, the full pipeline (`estimate_pose`). *Rotations*: \
         random yaw, 0.3 mm depth noise; *Slant*: part tilted 10–20° about a random horizontal axis; *Occlusion*: a \
         post in front of the part; *Overshine*: 0.6 mm noise and 25 % dropout (saturated returns); *Overdark*: \
         55 % dropout and 0.5 mm noise (dark pixels give no depth); *Clutter*: four distractors around the part. \
         Template feature points: the template's training-view feature points merged on its 5 mm feature voxel \
         grid; matched: those whose FPFH nearest scene feature lies within {:.0} mm of them after registration. \
         Success: within {:.0}° and {:.0} mm of the truth. Time: wall time of the whole pipeline on this \
         machine (the paper times the matching only).\n",
        o.match_distance * 1e3,
        o.max_rotation_error.to_degrees(),
        o.max_translation_error * 1e3
    );
    let _ = writeln!(
        md,
        "| condition | template points | matched | rate / % | time / ms | success / % | mean error / ° | mean error / mm | paper: template, matched, rate / %, time / ms |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|");
    for (r, p) in t2.rows.iter().zip(PAPER_TABLE2) {
        let _ = writeln!(
            md,
            "| {} | {} | {:.1} | {:.2} | {:.1} | {:.0} | {:.3} | {:.3} | {}, {}, {:.2}, {:.0} |",
            r.condition.name(),
            r.template_points,
            r.matched_points,
            r.matching_rate_pct,
            r.mean_time_ms,
            r.success_rate_pct,
            r.mean_rotation_error_deg,
            r.mean_translation_error_mm,
            p.1,
            p.2,
            p.3,
            p.4
        );
    }
    let _ = writeln!(
        md,
        "\nA single view sees at most about half of the part, so the rate here is bounded near 50 %; the paper's \
         355 'stable points' are a view-specific selection it does not define further.\n"
    );

    let _ = writeln!(
        md,
        "## Table 3: flat objects in the camera frame\n\nFive 44 x 32 x 16 mm parts (random yaw, placed within \
         ±{:.0} mm of nominal) on the corners and centre of a 100 mm square; camera 320 x 240 px, f = 600 px, \
         {:.1} m away, tilted {:.0}°, {:.1} mm depth noise; each part registered in a {:.0} mm region of interest \
         around its nominal place. α, β, γ: R = Rx(α) Ry(β) Rz(γ) of a half turn about \
         x times camera ← part, so a flat part reads α = camera tilt, β = 0, γ = its yaw.\n",
        po.placement_jitter * 1e3,
        po.distance,
        po.tilt.to_degrees(),
        po.depth_noise * 1e3,
        po.roi_radius * 1e3
    );
    objects_table(&mut md, &t3, &PAPER_TABLE3);
    let _ = writeln!(
        md,
        "\nIn-plane distances between the parts (all pairs): largest error {:.3} mm (paper: at most {:.2} mm).\n",
        t3.max_error_mm, PAPER_TABLE3_MAX_ERROR_MM
    );
    pairs_table(&mut md, &t3, "distance", None);

    let _ = writeln!(
        md,
        "\n## Table 4: stacked objects in the camera frame\n\nThe same parts at the paper's layers: object 5 on the \
         table, 1 and 3 on 4 mm plates, 2 on a 36 mm and 4 on a 56 mm shelf (80 x 80 mm, wider than the region of interest); same camera and noise.\n"
    );
    objects_table(&mut md, &t4, &PAPER_TABLE4);
    let _ = writeln!(
        md,
        "\nRelative depth (camera Z_b − Z_a) errors for the paper's pairs: largest {:.3} mm.\n",
        t4.max_error_mm
    );
    let paper_depth: Vec<f64> = PAPER_TABLE4_DEPTH_ERRORS.iter().map(|p| p.2).collect();
    pairs_table(&mut md, &t4, "ΔZ", Some(&paper_depth));

    Ok(Section {
        name: "pointcloud",
        markdown: md,
        json: json!({
            "seed": options.seed,
            "table2": t2,
            "table3": t3,
            "table4": t4,
            "paper": {
                "table2": PAPER_TABLE2,
                "table3": PAPER_TABLE3,
                "table3_max_error_mm": PAPER_TABLE3_MAX_ERROR_MM,
                "table4": PAPER_TABLE4,
                "table4_depth_errors": PAPER_TABLE4_DEPTH_ERRORS,
            },
        }),
    })
}

/// Per-object poses beside the paper's.
fn objects_table(md: &mut String, t: &PositioningTable, paper: &[[f64; 6]; 5]) {
    let _ = writeln!(
        md,
        "| object | X / mm | Y / mm | Z / mm | α / ° | β / ° | γ / ° | error / mm | error / ° | paper: X, Y, Z, α, β, γ |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|");
    for (o, p) in t.objects.iter().zip(paper) {
        let ps: Vec<String> = p.iter().map(|v| format!("{v}")).collect();
        let _ = writeln!(
            md,
            "| {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.3} | {:.3} | {} |",
            o.number,
            o.x_mm,
            o.y_mm,
            o.z_mm,
            o.alpha_deg,
            o.beta_deg,
            o.gamma_deg,
            o.position_error_mm,
            o.rotation_error_deg,
            ps.join(", ")
        );
    }
}

/// Pair errors, with the paper's errors when it gives them per pair.
fn pairs_table(md: &mut String, t: &PositioningTable, what: &str, paper: Option<&[f64]>) {
    let _ = writeln!(
        md,
        "| pair | {what} measured / mm | {what} true / mm | error / mm | paper error / mm |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|");
    for (k, p) in t.pairs.iter().enumerate() {
        let pe = paper
            .and_then(|v| v.get(k))
            .map_or("–".to_string(), |v| format!("{v:.2}"));
        let _ = writeln!(
            md,
            "| {}–{} | {:.3} | {:.3} | {:.3} | {pe} |",
            p.a, p.b, p.measured_mm, p.truth_mm, p.error_mm
        );
    }
}
