//! The paper's planning benchmark (§4.1): Table 5 (2-D, 25 trials) and Table 6 (3-D, 50 trials).
//!
//! For a scenario, every planner runs `trials` times with seeds `seed, seed + 1, ...` under the
//! scenario's iteration limit; a row reports the solved count and, over the solved trials, the
//! mean path cost, mean and median time and mean tree nodes, beside the paper's numbers where it
//! has them. Rows: RRT, RRT*, RRT-Connect (raw paths, as the paper's baselines), the improved
//! RRT ("Ours", all improvements on) and one ablation per improvement switched off.
//!
//! Entry points: [`run_benchmark`] (any shipped scenario), [`run_table5`], [`run_table6`]; the
//! result is a serialisable [`BenchReport`] with [`BenchReport::to_csv`] and
//! [`BenchReport::to_markdown`].

use std::time::Duration;

use serde::{Deserialize, Serialize};

use crate::error::{PlanError, Result};
use crate::planner::{
    AnyPlanner, ImprovedRrt, ImprovedRrtSettings, Limits, NearSelection, Planner, Problem, Rrt,
    RrtConnect, RrtConnectSettings, RrtSettings, RrtStar, RrtStarSettings,
};
use crate::postprocess::Pruning;
use crate::scenario::Scenario;
use crate::space::ConfigurationSpace;

/// One row of the paper's tables.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PaperRow {
    /// Mean path cost (mm).
    pub cost: f64,
    /// Mean running time (s).
    pub time_s: f64,
    /// Mean node number.
    pub nodes: f64,
}

/// Table 5 (2-D): RRT, RRT*, RRT-Connect, Ours.
pub const TABLE5: [PaperRow; 4] = [
    PaperRow {
        cost: 1452.3,
        time_s: 0.656,
        nodes: 308.0,
    },
    PaperRow {
        cost: 1171.1,
        time_s: 0.579,
        nodes: 625.0,
    },
    PaperRow {
        cost: 1355.5,
        time_s: 0.458,
        nodes: 155.0,
    },
    PaperRow {
        cost: 1048.2,
        time_s: 0.268,
        nodes: 60.0,
    },
];

/// Table 6 (3-D): RRT, RRT*, RRT-Connect, Ours.
pub const TABLE6: [PaperRow; 4] = [
    PaperRow {
        cost: 1945.5,
        time_s: 71.5,
        nodes: 2255.0,
    },
    PaperRow {
        cost: 1777.7,
        time_s: 28.3,
        nodes: 833.0,
    },
    PaperRow {
        cost: 1710.8,
        time_s: 20.5,
        nodes: 750.0,
    },
    PaperRow {
        cost: 1701.7,
        time_s: 7.8,
        nodes: 366.0,
    },
];

/// Benchmark options.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BenchOptions {
    /// Trials per planner (`None`: the scenario's `trials`).
    pub trials: Option<usize>,
    /// Seed of the first trial.
    pub seed: u64,
    /// Wall-clock limit per trial.
    pub max_time: Duration,
    /// Include the ablation rows.
    pub ablations: bool,
}

impl Default for BenchOptions {
    fn default() -> Self {
        Self {
            trials: None,
            seed: 0,
            max_time: Duration::from_secs(10),
            ablations: true,
        }
    }
}

/// One planner's aggregated results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BenchRow {
    /// Planner (or ablation) name.
    pub planner: String,
    /// Trials run.
    pub trials: usize,
    /// Trials solved.
    pub solved: usize,
    /// Mean path cost over solved trials.
    pub mean_cost: f64,
    /// Mean raw (before pruning/smoothing) path cost over solved trials.
    pub mean_raw_cost: f64,
    /// Mean time over solved trials (s).
    pub mean_time_s: f64,
    /// Median time over solved trials (s).
    pub median_time_s: f64,
    /// Mean tree nodes over solved trials.
    pub mean_nodes: f64,
    /// Mean collision queries over solved trials.
    pub mean_collision_checks: f64,
    /// The paper's row, for the four main planners.
    pub paper: Option<PaperRow>,
}

/// The benchmark of one scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BenchReport {
    /// Scenario name.
    pub scenario: String,
    /// Map dimension.
    pub dimension: usize,
    /// Straight-line start–goal distance (a lower bound on every path cost).
    pub straight_line: f64,
    /// Iteration limit per trial.
    pub max_iterations: usize,
    /// One row per planner.
    pub rows: Vec<BenchRow>,
}

/// The improved RRT as the benchmark runs it on `sc`: the paper's settings with the scenario's
/// step and its distance and environment gains for the near-point selection.
pub fn improved_settings(sc: &Scenario) -> ImprovedRrtSettings {
    let mut ours = ImprovedRrtSettings::paper(sc.settings.step);
    ours.near_selection = Some(NearSelection {
        k: 8,
        distance_gain: sc.settings.distance_gain,
        environment_gain: sc.settings.environment_gain,
    });
    ours
}

fn variants(sc: &Scenario, ablations: bool) -> Vec<(String, AnyPlanner, Option<usize>)> {
    let step = sc.settings.step;
    let ours = improved_settings(sc);
    let mut v = vec![
        (
            "RRT".to_string(),
            AnyPlanner::Rrt(Rrt {
                settings: RrtSettings::new(step),
            }),
            Some(0),
        ),
        (
            "RRT*".to_string(),
            AnyPlanner::RrtStar(RrtStar {
                settings: RrtStarSettings::new(step),
            }),
            Some(1),
        ),
        (
            "RRT-Connect".to_string(),
            AnyPlanner::RrtConnect(RrtConnect {
                settings: RrtConnectSettings::new(step),
            }),
            Some(2),
        ),
        (
            "Ours (improved RRT)".to_string(),
            AnyPlanner::Improved(ImprovedRrt { settings: ours }),
            Some(3),
        ),
    ];
    if ablations {
        let mut add = |name: &str, f: &dyn Fn(&mut ImprovedRrtSettings)| {
            let mut s = ours;
            f(&mut s);
            v.push((
                format!("Ours - {name}"),
                AnyPlanner::Improved(ImprovedRrt { settings: s }),
                None,
            ));
        };
        add("virtual goal", &|s| s.virtual_goal = false);
        add("adaptive step", &|s| s.adaptive_step = false);
        add("near selection", &|s| s.near_selection = None);
        add("two-way pruning (one-way)", &|s| {
            s.post.pruning = Pruning::Forward
        });
        add("pruning", &|s| s.post.pruning = Pruning::None);
        add("smoothing", &|s| s.post.smoothing = None);
    }
    v
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

/// Median of a slice (NaN when empty).
pub(crate) fn median(v: &[f64]) -> f64 {
    quantile(v, 0.5)
}

/// Linear-interpolation quantile `q in [0, 1]` of a slice (NaN when empty).
pub(crate) fn quantile(v: &[f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let x = q * (s.len() - 1) as f64;
    let (lo, hi) = (x.floor() as usize, x.ceil() as usize);
    s[lo] + (x - lo as f64) * (s[hi] - s[lo])
}

fn run_rows<const N: usize, S: ConfigurationSpace<N>>(
    sc: &Scenario,
    space: &S,
    problem: &Problem<N>,
    options: &BenchOptions,
    paper: Option<&[PaperRow; 4]>,
) -> Result<Vec<BenchRow>> {
    let trials = options.trials.unwrap_or(sc.settings.trials);
    if trials == 0 {
        return Err(PlanError::InvalidSetting {
            name: "trials",
            message: "must be >= 1".into(),
        });
    }
    let limits = Limits::new(sc.settings.max_iterations, options.max_time);
    let mut rows = Vec::new();
    for (name, variant, paper_index) in variants(sc, options.ablations) {
        let (mut cost, mut raw, mut time, mut nodes, mut checks) =
            (vec![], vec![], vec![], vec![], vec![]);
        for t in 0..trials {
            let r =
                Planner::<N>::solve(&variant, space, problem, &limits, options.seed + t as u64)?;
            if r.solved {
                cost.push(r.cost);
                raw.push(r.raw_cost);
                time.push(r.time.as_secs_f64());
                nodes.push(r.tree_nodes as f64);
                checks.push(r.collision_checks as f64);
            }
        }
        rows.push(BenchRow {
            planner: name,
            trials,
            solved: cost.len(),
            mean_cost: mean(&cost),
            mean_raw_cost: mean(&raw),
            mean_time_s: mean(&time),
            median_time_s: median(&time),
            mean_nodes: mean(&nodes),
            mean_collision_checks: mean(&checks),
            paper: paper.zip(paper_index).map(|(p, i)| p[i]),
        });
    }
    Ok(rows)
}

/// Run the benchmark on a 2-D or 3-D scenario; `paper` rows are attached for the paper's two
/// scenarios (dimension 2: Table 5, dimension 3: Table 6).
pub fn run_benchmark(scenario: &Scenario, options: &BenchOptions) -> Result<BenchReport> {
    let dimension = scenario.dimension();
    let (rows, straight_line) = match dimension {
        2 => {
            let (map, problem) = scenario.map2()?;
            let d = crate::space::distance(&problem.start, &problem.goal);
            (
                run_rows(scenario, &map, &problem, options, Some(&TABLE5))?,
                d,
            )
        }
        3 => {
            let (map, problem) = scenario.map3()?;
            let d = crate::space::distance(&problem.start, &problem.goal);
            (
                run_rows(scenario, &map, &problem, options, Some(&TABLE6))?,
                d,
            )
        }
        d => {
            return Err(PlanError::InvalidSetting {
                name: "scenario dimension",
                message: format!("the benchmark handles 2-D and 3-D maps, got {d}"),
            })
        }
    };
    Ok(BenchReport {
        scenario: scenario.name.clone(),
        dimension,
        straight_line,
        max_iterations: scenario.settings.max_iterations,
        rows,
    })
}

/// Table 5: the 2-D scenario file (e.g. `data/scenarios/paper_2d.toml`), 25 trials by default.
pub fn run_table5(scenario_file: &std::path::Path, options: &BenchOptions) -> Result<BenchReport> {
    let sc = Scenario::from_file(scenario_file)?;
    if sc.dimension() != 2 {
        return Err(PlanError::WrongLength {
            what: "Table 5 scenario bounds",
            expected: 2,
            got: sc.dimension(),
        });
    }
    run_benchmark(&sc, options)
}

/// Table 6: the 3-D scenario file (e.g. `data/scenarios/paper_3d.toml`), 50 trials by default.
pub fn run_table6(scenario_file: &std::path::Path, options: &BenchOptions) -> Result<BenchReport> {
    let sc = Scenario::from_file(scenario_file)?;
    if sc.dimension() != 3 {
        return Err(PlanError::WrongLength {
            what: "Table 6 scenario bounds",
            expected: 3,
            got: sc.dimension(),
        });
    }
    run_benchmark(&sc, options)
}

fn fmt_opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "–".to_string(), |x| format!("{x:.digits$}"))
}

impl BenchReport {
    /// CSV with a header line; one line per row.
    pub fn to_csv(&self) -> String {
        let mut s = String::from(
            "scenario,planner,trials,solved,mean_cost,mean_raw_cost,mean_time_s,median_time_s,mean_nodes,mean_collision_checks,paper_cost,paper_time_s,paper_nodes\n",
        );
        for r in &self.rows {
            let p = |f: fn(&PaperRow) -> f64| {
                r.paper.as_ref().map_or(String::new(), |p| f(p).to_string())
            };
            s.push_str(&format!(
                "{},{},{},{},{:.3},{:.3},{:.6e},{:.6e},{:.2},{:.1},{},{},{}\n",
                self.scenario,
                r.planner,
                r.trials,
                r.solved,
                r.mean_cost,
                r.mean_raw_cost,
                r.mean_time_s,
                r.median_time_s,
                r.mean_nodes,
                r.mean_collision_checks,
                p(|p| p.cost),
                p(|p| p.time_s),
                p(|p| p.nodes)
            ));
        }
        s
    }

    /// A markdown table with the paper's numbers beside ours.
    pub fn to_markdown(&self) -> String {
        let mut s = format!(
            "Scenario `{}` ({}-D, {} iterations per trial; straight-line lower bound {:.1}).\n\n\
             | planner | solved | cost | paper cost | raw cost | mean time (ms) | median time (ms) | paper time (s) | nodes | paper nodes |\n\
             |---|---|---|---|---|---|---|---|---|---|\n",
            self.scenario, self.dimension, self.max_iterations, self.straight_line
        );
        for r in &self.rows {
            s.push_str(&format!(
                "| {} | {}/{} | {:.1} | {} | {:.1} | {:.3} | {:.3} | {} | {:.1} | {} |\n",
                r.planner,
                r.solved,
                r.trials,
                r.mean_cost,
                fmt_opt(r.paper.map(|p| p.cost), 1),
                r.mean_raw_cost,
                r.mean_time_s * 1e3,
                r.median_time_s * 1e3,
                fmt_opt(r.paper.map(|p| p.time_s), 3),
                r.mean_nodes,
                fmt_opt(r.paper.map(|p| p.nodes), 0),
            ));
        }
        s
    }
}
