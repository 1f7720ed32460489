//! `rotcal plan` and `rotcal bench`: planning on scenario files and the planner benchmark.

use std::path::PathBuf;
use std::time::Duration;

use clap::Args;
use rotcal_plan::bench_runner::{improved_settings, run_benchmark, BenchOptions};
use rotcal_plan::planner::{ImprovedRrt, Limits, Planner};
use rotcal_plan::scenario::Scenario;

use super::output::{check_writable, prepare_dir, write_new};
use crate::reproduce::planning::{PAPER_2D, PAPER_3D};

/// Arguments of `rotcal plan`.
#[derive(Debug, Args)]
pub struct PlanArgs {
    /// Scenario file (TOML, see `data/scenarios/`).
    scenario: PathBuf,
    /// Seed of the planner.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Write the path as CSV (one state per line) to this file.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Overwrite `--out` if it exists.
    #[arg(long)]
    force: bool,
}

/// Arguments of `rotcal bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Scenario files (default: the paper's 2-D and 3-D maps, Tables 5 and 6).
    scenarios: Vec<PathBuf>,
    /// Trials per planner (default: each scenario's).
    #[arg(long)]
    trials: Option<usize>,
    /// Seed of the first trial.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Leave out the ablation rows.
    #[arg(long)]
    no_ablations: bool,
    /// Write CSV and JSON per scenario into this directory.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Overwrite existing files in `--out`.
    #[arg(long)]
    force: bool,
}

/// Runs the improved RRT once on a 2-D or 3-D scenario and prints the result.
pub fn plan(args: PlanArgs) -> Result<(), String> {
    if let Some(out) = &args.out {
        check_writable(out, args.force)?;
    }
    let scenario = Scenario::from_file(&args.scenario).map_err(|e| e.to_string())?;
    let planner = ImprovedRrt {
        settings: improved_settings(&scenario),
    };
    let limits = Limits::new(scenario.settings.max_iterations, Duration::from_secs(30));
    let (solved, cost, nodes, iterations, time, path): (
        bool,
        f64,
        usize,
        usize,
        Duration,
        Vec<Vec<f64>>,
    ) = match scenario.dimension() {
        2 => {
            let (map, problem) = scenario.map2().map_err(|e| e.to_string())?;
            let r = planner
                .solve(&map, &problem, &limits, args.seed)
                .map_err(|e| e.to_string())?;
            (
                r.solved,
                r.cost,
                r.tree_nodes,
                r.iterations,
                r.time,
                r.path.iter().map(|s| s.to_vec()).collect(),
            )
        }
        3 => {
            let (map, problem) = scenario.map3().map_err(|e| e.to_string())?;
            let r = planner
                .solve(&map, &problem, &limits, args.seed)
                .map_err(|e| e.to_string())?;
            (
                r.solved,
                r.cost,
                r.tree_nodes,
                r.iterations,
                r.time,
                r.path.iter().map(|s| s.to_vec()).collect(),
            )
        }
        d => {
            return Err(format!(
                "rotcal plan handles 2-D and 3-D scenarios, got {d}-D"
            ))
        }
    };
    println!(
        "scenario {}: solved {solved}, cost {cost:.1}, {} path states, {nodes} tree nodes, {iterations} iterations, {:.3} ms",
        scenario.name,
        path.len(),
        time.as_secs_f64() * 1e3
    );
    if let Some(out) = args.out {
        let text: String = path
            .iter()
            .map(|s| {
                s.iter()
                    .map(|v| format!("{v:.6}"))
                    .collect::<Vec<_>>()
                    .join(",")
                    + "\n"
            })
            .collect();
        write_new(&out, &text, args.force)?;
    }
    Ok(())
}

/// Runs the planner benchmark on each scenario and prints the markdown tables.
pub fn bench(args: BenchArgs) -> Result<(), String> {
    let scenarios: Vec<Scenario> = if args.scenarios.is_empty() {
        vec![
            Scenario::from_toml_str(PAPER_2D, "data/scenarios/paper_2d.toml")
                .map_err(|e| e.to_string())?,
            Scenario::from_toml_str(PAPER_3D, "data/scenarios/paper_3d.toml")
                .map_err(|e| e.to_string())?,
        ]
    } else {
        args.scenarios
            .iter()
            .map(|p| Scenario::from_file(p).map_err(|e| e.to_string()))
            .collect::<Result<_, _>>()?
    };
    if let Some(out) = &args.out {
        let files: Vec<String> = scenarios
            .iter()
            .flat_map(|s| [format!("{}.csv", s.name), format!("{}.json", s.name)])
            .collect();
        let names: Vec<&str> = files.iter().map(String::as_str).collect();
        prepare_dir(out, &names, args.force)?;
    }
    let options = BenchOptions {
        trials: args.trials,
        seed: args.seed,
        ablations: !args.no_ablations,
        ..BenchOptions::default()
    };
    for scenario in &scenarios {
        let report = run_benchmark(scenario, &options).map_err(|e| e.to_string())?;
        println!("{}", report.to_markdown());
        if let Some(out) = &args.out {
            let csv = out.join(format!("{}.csv", scenario.name));
            let json = out.join(format!("{}.json", scenario.name));
            write_new(&csv, &report.to_csv(), args.force)?;
            let text = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
            write_new(&json, &text, args.force)?;
        }
    }
    Ok(())
}
