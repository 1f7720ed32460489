//! Report section: the improved nine-point calibration (paper §3.1): how much a tool-length
//! assembly error degrades the plain nine-point map and how much calibrating the tool first
//! (pivot calibration at one fixed point) recovers.

use std::fmt::Write as _;

use nalgebra::Vector3;
use rotcal_calib::improved_nine_point::{simulate_tool_error, ToolErrorConfig};
use serde_json::json;

use super::{ReproduceOptions, Section};

/// Runs the tool-error study on rotcal6 for several assembly errors, averaged over seeded
/// trials.
pub(crate) fn run(options: &ReproduceOptions) -> Result<Section, String> {
    let robot = rotcal_core::robots::rotcal6();
    let trials = options
        .trials
        .unwrap_or(if options.quick { 5 } else { 50 })
        .min(200);
    let errors_mm = [0.5, 1.0, 2.0, 5.0];
    let base = ToolErrorConfig::default();
    let mut md = String::new();
    let _ = writeln!(
        md,
        "## §3.1: improved nine-point calibration (tool-length error)\n"
    );
    let _ = writeln!(
        md,
        "rotcal6 touches a 3 x 3 grid ({:.0} mm spacing) on a plane with a {:.0} mm tool tilted {:.0}°, seen by the \
         paper's 5 mm global camera {:.1} m above (pixel noise {:.1} px, joint noise {:.3}°). The tool is mounted \
         longer than nominal by the error below. *Plain*: the nine-point map from the nominal tool. *Improved*: \
         the tool is first found by pivot calibration ({} poses at one fixed point), then the nine robot points are \
         recomputed and refitted. Map errors are against the true pixel → plane map on a 7 x 7 grid, mean over \
         {trials} seeded trials.\n",
        1e3 * base.grid_spacing,
        1e3 * base.nominal_tool.z,
        base.tilt.to_degrees(),
        base.camera_height,
        base.pixel_noise,
        base.joint_noise.to_degrees(),
        base.pivot_poses
    );
    let _ = writeln!(md, "| tool error / mm | plain RMS / mm | plain max / mm | improved RMS / mm | improved max / mm | tool recovered within / mm |");
    let _ = writeln!(md, "|---|---|---|---|---|---|");
    let mut rows = Vec::new();
    for &e in &errors_mm {
        let (mut pr, mut pm, mut ir, mut im, mut te) = (0.0, 0.0f64, 0.0, 0.0f64, 0.0f64);
        for k in 0..trials {
            let config = ToolErrorConfig {
                tool_error: Vector3::new(0.0, 0.0, e * 1e-3),
                seed: options.seed.wrapping_mul(1000).wrapping_add(k as u64),
                ..base
            };
            let r = simulate_tool_error(&robot, &config).map_err(|e| e.to_string())?;
            pr += r.plain_error.rms;
            pm = pm.max(r.plain_error.max);
            ir += r.improved_error.rms;
            im = im.max(r.improved_error.max);
            te = te.max((r.pivot.tool_offset - (config.nominal_tool + config.tool_error)).norm());
        }
        let n = trials as f64;
        let _ = writeln!(
            md,
            "| {e:.1} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} |",
            1e3 * pr / n,
            1e3 * pm,
            1e3 * ir / n,
            1e3 * im,
            1e3 * te
        );
        rows.push(json!({"tool_error_m": e * 1e-3, "plain_rms_m": pr / n, "plain_max_m": pm,
                          "improved_rms_m": ir / n, "improved_max_m": im, "tool_error_after_pivot_m": te}));
    }
    let _ = writeln!(
        md,
        "\nThe paper gives no numbers for this step. Its closed form for d6 (eq. 35) has a sign error in the \
         denominator and a PUMA-specific offset term; rotcal's derivation for modified D-H frames is \
         d6 = (c1·p_y − s1·p_x − σ(d2 + d3)) / (c1·a_y − s1·a_x), σ = −sin α1 (see `rotcal_calib::tcp`), \
         and it is blind to tools pointing within the arm plane, so rotcal uses pivot calibration here.\n"
    );
    Ok(Section {
        name: "nine_point",
        markdown: md,
        json: json!({"trials": trials, "seed": options.seed, "rows": rows}),
    })
}
