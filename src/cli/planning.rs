//! `rotcal plan` and `rotcal bench`: planning on scenario files and the planner benchmark.

use std::path::PathBuf;
use std::time::Duration;

use clap::Args;
use rotcal_plan::bench_runner::{improved_settings, run_benchmark, BenchOptions};
use rotcal_plan::planner::{ImprovedRrt, Limits, PlanResult, Planner};
use rotcal_plan::scenario::Scenario;

use nalgebra::{Isometry3, Point3};
use rotcal_core::mesh::TriMesh;
use rotcal_plan::map::{Map2, Map3};
use rotcal_plan::obstacles::{Obstacle2, Obstacle3};
use rotcal_plan::ConfigurationSpace;
use serde_json::{json, Value};

use super::output::{check_writable, in_file, print_line};
use super::staging::Staged;
use crate::mcap_log::{self, McapLog};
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
    /// Also write an MCAP log for Foxglove (the map's obstacles, the path as a line strip, in
    /// the scenario's units, frame `map`) to this file.
    #[arg(long)]
    mcap: Option<PathBuf>,
    /// Overwrite `--out` and `--mcap` if they exist.
    #[arg(long)]
    force: bool,
}

/// Arguments of `rotcal bench`.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct BenchArgs {
    /// Another benchmark instead of the scenario files' one.
    #[command(subcommand)]
    command: Option<BenchCommand>,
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

/// The benchmarks besides the planner benchmark on scenario files.
#[derive(Debug, clap::Subcommand)]
pub enum BenchCommand {
    /// MotionBenchMaker problem files (`mbm-json-v1`) on any robot: RRT-Connect with VAMP's
    /// options, the summary table, per-problem JSON with `--out`.
    Mbm(super::mbm::MbmArgs),
}

/// Runs the improved RRT once on a 2-D or 3-D scenario and prints the result.
pub fn plan(args: PlanArgs) -> Result<(), String> {
    for path in [&args.out, &args.mcap].into_iter().flatten() {
        check_writable(path, args.force)?;
    }
    let file = in_file(&args.scenario);
    let scenario = Scenario::from_file(&args.scenario).map_err(&file)?;
    let planner = ImprovedRrt {
        settings: improved_settings(&scenario),
    };
    let limits = Limits::new(scenario.settings.max_iterations, Duration::from_secs(30));
    let obstacle_colour = mcap_log::colour(0.45, 0.55, 0.65, 0.7);
    let ((solved, cost, nodes, iterations, time, path), obstacles): (Outcome, Primitives) =
        match scenario.dimension() {
            2 => {
                let (map, problem) = scenario.map2().map_err(&file)?;
                let r = planner
                    .solve(&map, &problem, &limits, args.seed)
                    .map_err(&file)?;
                let b = map.bounds();
                let height = 0.02 * (b.upper[0] - b.lower[0]).max(b.upper[1] - b.lower[1]);
                (
                    outcome(&r),
                    map2_primitives(&map, height, &obstacle_colour)?,
                )
            }
            3 => {
                let (map, problem) = scenario.map3().map_err(&file)?;
                let r = planner
                    .solve(&map, &problem, &limits, args.seed)
                    .map_err(&file)?;
                (outcome(&r), map3_primitives(&map, &obstacle_colour)?)
            }
            d => {
                return Err(format!(
                    "rotcal plan handles 2-D and 3-D scenarios, got {d}-D"
                ))
            }
        };
    print_line(&format!(
        "scenario {}: solved {solved}, cost {cost:.1}, {} path states, {nodes} tree nodes, {iterations} iterations, {:.3} ms",
        scenario.name,
        path.len(),
        time.as_secs_f64() * 1e3
    ))?;
    if !solved {
        return Err(format!(
            "{}: no path found in {iterations} iterations; nothing written",
            args.scenario.display()
        ));
    }
    // Both outputs under temporary names, renamed into place together (see `staging`).
    let mut staged = Vec::new();
    if let Some(out) = &args.out {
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
        let file = Staged::file(out, args.force)?;
        std::fs::write(file.path(), text).map_err(|e| format!("{}: {e}", out.display()))?;
        staged.push(file);
    }
    if let Some(mcap) = &args.mcap {
        let points = path_points(&path);
        let file = Staged::file(mcap, args.force)?;
        let mut log = McapLog::create(file.path())?;
        let stamp = log.stamp(0.0);
        let line = mcap_log::line_strip(
            &points,
            0.005 * scale_of(&points),
            mcap_log::colour(0.84, 0.15, 0.16, 1.0),
        );
        let entities = vec![
            mcap_log::entity(&stamp, "map", "obstacles", mcap_log::by_kind(obstacles)),
            mcap_log::entity(&stamp, "map", "path", vec![("lines", vec![line])]),
        ];
        log.scene_update("/plan/scene", 0.0, entities)?;
        log.finish()?;
        staged.push(file);
    }
    for file in staged {
        file.commit()?;
    }
    Ok(())
}

/// What `rotcal plan` reports of a run: solved, cost, tree nodes, iterations, time, path states.
type Outcome = (bool, f64, usize, usize, Duration, Vec<Vec<f64>>);

/// The [`Outcome`] of a planning result of either dimension.
fn outcome<const N: usize>(r: &PlanResult<N>) -> Outcome {
    (
        r.solved,
        r.cost,
        r.tree_nodes,
        r.iterations,
        r.time,
        r.path.iter().map(|s| s.to_vec()).collect(),
    )
}

/// Foxglove primitives `(kind, primitive)`.
type Primitives = Vec<(&'static str, Value)>;

/// Path states as 3-D points (2-D paths on z = 0).
fn path_points(path: &[Vec<f64>]) -> Vec<Point3<f64>> {
    path.iter()
        .map(|s| Point3::new(s[0], s[1], s.get(2).copied().unwrap_or(0.0)))
        .collect()
}

/// The extent of `points` (at least 1), for line widths that show at the map's scale.
fn scale_of(points: &[Point3<f64>]) -> f64 {
    let mut lo = Point3::from(nalgebra::Vector3::repeat(f64::INFINITY));
    let mut hi = -lo;
    for p in points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    (hi - lo).amax().max(1.0)
}

/// A vertical prism over a convex polygon from `z0` to `z1`, as a closed triangle mesh.
fn prism_mesh(vertices: &[[f64; 2]], z0: f64, z1: f64) -> Result<TriMesh, String> {
    let n = vertices.len() as u32;
    let mut points: Vec<Point3<f64>> = vertices
        .iter()
        .map(|v| Point3::new(v[0], v[1], z0))
        .collect();
    points.extend(vertices.iter().map(|v| Point3::new(v[0], v[1], z1)));
    let mut triangles = Vec::new();
    for i in 1..n - 1 {
        triangles.push([0, i + 1, i]);
        triangles.push([n, n + i, n + i + 1]);
    }
    for i in 0..n {
        let j = (i + 1) % n;
        triangles.push([i, j, n + j]);
        triangles.push([i, n + j, n + i]);
    }
    TriMesh::new(points, triangles).map_err(|e| e.to_string())
}

/// Foxglove primitives of a 2-D map's obstacles, drawn as solids `height` high on z = 0.
fn map2_primitives(map: &Map2, height: f64, colour: &Value) -> Result<Primitives, String> {
    let origin = Isometry3::identity();
    map.obstacles()
        .iter()
        .map(|o| match o {
            Obstacle2::Circle(c) => {
                let pose = Isometry3::translation(c.center[0], c.center[1], 0.5 * height);
                let d = 2.0 * c.radius;
                Ok(("cylinders", json!({"pose": mcap_log::pose_json(&pose), "size": {"x": d, "y": d, "z": height}, "bottom_scale": 1.0, "top_scale": 1.0, "color": colour})))
            }
            Obstacle2::Polygon(p) => Ok((
                "triangles",
                mcap_log::triangle_list(&prism_mesh(p.vertices(), 0.0, height)?, &origin, colour),
            )),
        })
        .collect()
}

/// Foxglove primitives of a 3-D map's obstacles.
fn map3_primitives(map: &Map3, colour: &Value) -> Result<Primitives, String> {
    let origin = Isometry3::identity();
    map.obstacles()
        .iter()
        .map(|o| match o {
            Obstacle3::Sphere(b) => {
                let pose = Isometry3::translation(b.center[0], b.center[1], b.center[2]);
                let d = 2.0 * b.radius;
                Ok(("spheres", json!({"pose": mcap_log::pose_json(&pose), "size": {"x": d, "y": d, "z": d}, "color": colour})))
            }
            Obstacle3::Prism(p) => Ok((
                "triangles",
                mcap_log::triangle_list(&prism_mesh(p.section.vertices(), p.z_min, p.z_max)?, &origin, colour),
            )),
        })
        .collect()
}

/// Runs the planner benchmark on each scenario and prints the markdown tables.
pub fn bench(args: BenchArgs) -> Result<(), String> {
    if let Some(BenchCommand::Mbm(mbm)) = args.command {
        return super::mbm::run(mbm);
    }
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
            .map(|p| Scenario::from_file(p).map_err(in_file(p)))
            .collect::<Result<_, _>>()?
    };
    // Every scenario's files go into a temporary folder, renamed into place once all have run
    // (see `staging`): a failing scenario leaves no partial output.
    let staged = args
        .out
        .as_ref()
        .map(|out| Staged::dir(out, args.force))
        .transpose()?;
    let options = BenchOptions {
        trials: args.trials,
        seed: args.seed,
        ablations: !args.no_ablations,
        ..BenchOptions::default()
    };
    for scenario in &scenarios {
        let report = run_benchmark(scenario, &options)
            .map_err(|e| format!("scenario '{}': {e}", scenario.name))?;
        print_line(&report.to_markdown())?;
        if let Some(out) = staged.as_ref().map(Staged::path) {
            let write = |path: PathBuf, text: String| {
                std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))
            };
            write(out.join(format!("{}.csv", scenario.name)), report.to_csv())?;
            let text = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
            write(out.join(format!("{}.json", scenario.name)), text)?;
        }
    }
    if let Some(staged) = staged {
        staged.commit()?;
    }
    Ok(())
}
