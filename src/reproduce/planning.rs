//! Report section: the planner comparison of the paper's §4.1 (Tables 5 and 6), with one
//! ablation row per improvement of the improved RRT.

use std::fmt::Write as _;
use std::time::Duration;

use rotcal_plan::bench_runner::{run_benchmark, BenchOptions, BenchReport};
use rotcal_plan::scenario::Scenario;
use serde_json::json;

use super::{ReproduceOptions, Section};

/// The paper's 2-D map (Table 5) as shipped in `data/scenarios/paper_2d.toml`.
pub const PAPER_2D: &str = include_str!("../../data/scenarios/paper_2d.toml");
/// The paper's 3-D map (Table 6) as shipped in `data/scenarios/paper_3d.toml`.
pub const PAPER_3D: &str = include_str!("../../data/scenarios/paper_3d.toml");

/// Runs Tables 5 and 6 (25 and 50 trials; 5 and 10 with `--quick`) and writes their CSV files.
pub(crate) fn run(options: &ReproduceOptions) -> Result<Section, String> {
    let mut md = String::new();
    let mut reports = Vec::new();
    for (table, text, name, full, quick) in [
        (5, PAPER_2D, "data/scenarios/paper_2d.toml", 25, 5),
        (6, PAPER_3D, "data/scenarios/paper_3d.toml", 50, 10),
    ] {
        let scenario = Scenario::from_toml_str(text, name).map_err(|e| e.to_string())?;
        let bench = BenchOptions {
            trials: Some(
                options
                    .trials
                    .unwrap_or(if options.quick { quick } else { full }),
            ),
            seed: options.seed,
            max_time: Duration::from_secs(10),
            ablations: true,
        };
        let report = run_benchmark(&scenario, &bench).map_err(|e| e.to_string())?;
        let path = options.out.join(format!("table{table}.csv"));
        std::fs::write(&path, report.to_csv()).map_err(|e| format!("{}: {e}", path.display()))?;
        let _ = writeln!(
            md,
            "## Table {table}: {}-D planner comparison (`{name}`)\n",
            report.dimension
        );
        md.push_str(&report.to_markdown());
        md.push('\n');
        reports.push(report);
    }
    let (r5, r6) = (&reports[0], &reports[1]);
    let _ = writeln!(
        md,
        "Costs are path lengths in map units (mm). The paper lists no obstacles, so both maps are rotcal's \
         (documented in the scenario files); only the settings (map size, start, goal, step, iterations, gains) \
         are the paper's. On the 2-D map the straight start–goal segment alone is {:.1} long, so the paper's \
         mean of 1048.2 is below what any path between its start and goal can cost. Times are this machine's, \
         per trial, and include post-processing where a row uses it.\n",
        r5.straight_line
    );
    let _ = r6;
    Ok(Section {
        name: "planning",
        markdown: md,
        json: json!({"table5": to_json(r5)?, "table6": to_json(r6)?}),
    })
}

fn to_json(r: &BenchReport) -> Result<serde_json::Value, String> {
    serde_json::to_value(r).map_err(|e| e.to_string())
}
