//! Figures 7 and 8: the tree and the path of each planner (RRT, RRT*, RRT-Connect, improved
//! RRT) on the paper's 2-D and 3-D maps, one seeded run each, drawn over the obstacles (the
//! 3-D map in an oblique projection).

use std::fmt::Write as _;
use std::path::Path;
use std::time::Duration;

use plotters::coord::Shift;
use plotters::prelude::*;
use rotcal_plan::bench_runner::improved_settings;
use rotcal_plan::map::{Map2, Map3};
use rotcal_plan::obstacles::{Obstacle2, Obstacle3};
use rotcal_plan::planner::{
    ImprovedRrt, Limits, PlanResult, Planner, Problem, Rrt, RrtConnect, RrtConnectSettings,
    RrtSettings, RrtStar, RrtStarSettings,
};
use rotcal_plan::scenario::Scenario;
use rotcal_plan::space::ConfigurationSpace;
use serde_json::json;

use super::planning::{PAPER_2D, PAPER_3D};
use super::{ReproduceOptions, Section};

/// Planner names in panel order.
const NAMES: [&str; 4] = ["RRT", "RRT*", "RRT-Connect", "improved RRT"];

/// One seeded run of each planner with the benchmark's settings for `scenario`.
fn solve_all<const N: usize, S: ConfigurationSpace<N>>(
    scenario: &Scenario,
    space: &S,
    problem: &Problem<N>,
    seed: u64,
) -> Result<Vec<PlanResult<N>>, String> {
    let step = scenario.settings.step;
    let limits = Limits::new(scenario.settings.max_iterations, Duration::from_secs(10));
    let e = |e: rotcal_plan::PlanError| e.to_string();
    Ok(vec![
        Rrt {
            settings: RrtSettings::new(step),
        }
        .solve(space, problem, &limits, seed)
        .map_err(e)?,
        RrtStar {
            settings: RrtStarSettings::new(step),
        }
        .solve(space, problem, &limits, seed)
        .map_err(e)?,
        RrtConnect {
            settings: RrtConnectSettings::new(step),
        }
        .solve(space, problem, &limits, seed)
        .map_err(e)?,
        ImprovedRrt {
            settings: improved_settings(scenario),
        }
        .solve(space, problem, &limits, seed)
        .map_err(e)?,
    ])
}

fn caption<const N: usize>(name: &str, r: &PlanResult<N>) -> String {
    if r.solved {
        format!("{name}: cost {:.0}, {} nodes", r.cost, r.tree_nodes)
    } else {
        format!("{name}: not solved, {} nodes", r.tree_nodes)
    }
}

fn summary<const N: usize>(results: &[PlanResult<N>]) -> Vec<serde_json::Value> {
    NAMES
        .iter()
        .zip(results)
        .map(|(n, r)| json!({"planner": n, "solved": r.solved, "cost": r.cost, "tree_nodes": r.tree_nodes, "path_states": r.path.len()}))
        .collect()
}

/// Writes `figure7_planners_2d.svg` and `figure8_planners_3d.svg`.
pub(crate) fn run(options: &ReproduceOptions) -> Result<Section, String> {
    let s2 = Scenario::from_toml_str(PAPER_2D, "data/scenarios/paper_2d.toml")
        .map_err(|e| e.to_string())?;
    let (map2, p2) = s2.map2().map_err(|e| e.to_string())?;
    let r2 = solve_all(&s2, &map2, &p2, options.seed)?;
    figure_2d(
        &options.out.join("figure7_planners_2d.svg"),
        &s2,
        &map2,
        &r2,
    )?;
    let s3 = Scenario::from_toml_str(PAPER_3D, "data/scenarios/paper_3d.toml")
        .map_err(|e| e.to_string())?;
    let (map3, p3) = s3.map3().map_err(|e| e.to_string())?;
    let r3 = solve_all(&s3, &map3, &p3, options.seed)?;
    figure_3d(
        &options.out.join("figure8_planners_3d.svg"),
        &s3,
        &map3,
        &r3,
    )?;
    let mut md = String::new();
    let _ = writeln!(md, "## Figures 7 and 8: trees and paths per planner\n");
    let _ = writeln!(
        md,
        "One run (seed {}) of each planner on the maps of Tables 5 and 6 with the benchmark's settings: tree edges \
         in blue, the returned path (after each planner's post-processing) in red, obstacles in grey. The \
         bidirectional planners grow two trees, from the start and from the goal. Figures: \
         `figure7_planners_2d.svg`, `figure8_planners_3d.svg` (oblique projection).\n",
        options.seed
    );
    let _ = writeln!(
        md,
        "| planner | 2-D cost | 2-D tree nodes | 3-D cost / mm | 3-D tree nodes |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|");
    for k in 0..4 {
        let _ = writeln!(
            md,
            "| {} | {:.1} | {} | {:.1} | {} |",
            NAMES[k], r2[k].cost, r2[k].tree_nodes, r3[k].cost, r3[k].tree_nodes
        );
    }
    md.push('\n');
    Ok(Section {
        name: "figures7_8",
        markdown: md,
        json: json!({"seed": options.seed, "figure7": summary(&r2), "figure8": summary(&r3)}),
    })
}

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

fn panels<'a>(path: &'a Path, title: &str) -> Result<(Area<'a>, Vec<Area<'a>>), String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let root = SVGBackend::new(path, (1100, 1000)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let titled = root
        .titled(title, ("sans-serif", 22))
        .map_err(|e| err(&e))?;
    let areas = titled.split_evenly((2, 2));
    Ok((root, areas))
}

const TREE: RGBColor = RGBColor(31, 119, 180);
const PATH: RGBColor = RGBColor(214, 39, 40);
const OBSTACLE: RGBColor = RGBColor(170, 170, 170);

fn figure_2d(
    path: &Path,
    scenario: &Scenario,
    map: &Map2,
    results: &[PlanResult<2>],
) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let (root, areas) = panels(
        path,
        &format!(
            "Figure 7: trees and paths on the 2-D map ({})",
            scenario.name
        ),
    )?;
    let (lo, hi) = (&scenario.lower, &scenario.upper);
    for ((area, r), name) in areas.iter().zip(results).zip(NAMES) {
        let mut chart = ChartBuilder::on(area)
            .caption(caption(name, r), ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(40)
            .build_cartesian_2d(lo[0]..hi[0], lo[1]..hi[1])
            .map_err(|e| err(&e))?;
        chart.configure_mesh().draw().map_err(|e| err(&e))?;
        for o in map.obstacles() {
            let outline: Vec<(f64, f64)> = match o {
                Obstacle2::Circle(b) => (0..48)
                    .map(|k| {
                        let a = std::f64::consts::TAU * k as f64 / 48.0;
                        (
                            b.center[0] + b.radius * a.cos(),
                            b.center[1] + b.radius * a.sin(),
                        )
                    })
                    .collect(),
                Obstacle2::Polygon(p) => p.vertices().iter().map(|v| (v[0], v[1])).collect(),
            };
            chart
                .draw_series(std::iter::once(Polygon::new(outline, OBSTACLE.filled())))
                .map_err(|e| err(&e))?;
        }
        chart
            .draw_series(r.tree.edges().map(|(a, b)| {
                PathElement::new(vec![(a[0], a[1]), (b[0], b[1])], TREE.stroke_width(1))
            }))
            .map_err(|e| err(&e))?;
        chart
            .draw_series(LineSeries::new(
                r.path.iter().map(|s| (s[0], s[1])),
                PATH.stroke_width(3),
            ))
            .map_err(|e| err(&e))?;
        let ends = [
            (scenario.start[0], scenario.start[1]),
            (scenario.goal[0], scenario.goal[1]),
        ];
        chart
            .draw_series(ends.iter().map(|p| Circle::new(*p, 6, BLACK.filled())))
            .map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))
}

fn figure_3d(
    path: &Path,
    scenario: &Scenario,
    map: &Map3,
    results: &[PlanResult<3>],
) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let (root, areas) = panels(
        path,
        &format!(
            "Figure 8: trees and paths on the 3-D map ({})",
            scenario.name
        ),
    )?;
    let (lo, hi) = (&scenario.lower, &scenario.upper);
    // plotters' 3-D axes: (x, y, z) with y up; map z (height) to the vertical axis.
    let p = |s: &[f64; 3]| (s[0], s[2], s[1]);
    for ((area, r), name) in areas.iter().zip(results).zip(NAMES) {
        let mut chart = ChartBuilder::on(area)
            .caption(caption(name, r), ("sans-serif", 16))
            .margin(10)
            .build_cartesian_3d(lo[0]..hi[0], lo[2]..hi[2], lo[1]..hi[1])
            .map_err(|e| err(&e))?;
        chart.with_projection(|mut pb| {
            pb.yaw = 0.6;
            pb.pitch = 0.35;
            pb.scale = 0.85;
            pb.into_matrix()
        });
        chart
            .configure_axes()
            .max_light_lines(2)
            .draw()
            .map_err(|e| err(&e))?;
        for o in map.obstacles() {
            let edges = match o {
                Obstacle3::Sphere(b) => {
                    // Three great circles.
                    let ring = |f: &dyn Fn(f64) -> [f64; 3]| -> Vec<[f64; 3]> {
                        (0..=36)
                            .map(|k| f(std::f64::consts::TAU * k as f64 / 36.0))
                            .collect()
                    };
                    let (c, r0) = (b.center, b.radius);
                    vec![
                        ring(&|a| [c[0] + r0 * a.cos(), c[1] + r0 * a.sin(), c[2]]),
                        ring(&|a| [c[0] + r0 * a.cos(), c[1], c[2] + r0 * a.sin()]),
                        ring(&|a| [c[0], c[1] + r0 * a.cos(), c[2] + r0 * a.sin()]),
                    ]
                }
                Obstacle3::Prism(pr) => {
                    let v = pr.section.vertices();
                    let ring = |z: f64| -> Vec<[f64; 3]> {
                        v.iter().chain(v.first()).map(|q| [q[0], q[1], z]).collect()
                    };
                    let mut e = vec![ring(pr.z_min), ring(pr.z_max)];
                    e.extend(
                        v.iter()
                            .map(|q| vec![[q[0], q[1], pr.z_min], [q[0], q[1], pr.z_max]]),
                    );
                    e
                }
            };
            for line in edges {
                chart
                    .draw_series(LineSeries::new(
                        line.iter().map(p),
                        OBSTACLE.stroke_width(1),
                    ))
                    .map_err(|e| err(&e))?;
            }
        }
        chart
            .draw_series(
                r.tree
                    .edges()
                    .map(|(a, b)| PathElement::new(vec![p(a), p(b)], TREE.mix(0.7))),
            )
            .map_err(|e| err(&e))?;
        chart
            .draw_series(LineSeries::new(r.path.iter().map(p), PATH.stroke_width(3)))
            .map_err(|e| err(&e))?;
        let start: [f64; 3] = std::array::from_fn(|i| scenario.start[i]);
        let goal: [f64; 3] = std::array::from_fn(|i| scenario.goal[i]);
        chart
            .draw_series(
                [start, goal]
                    .iter()
                    .map(|s| Circle::new(p(s), 5, BLACK.filled())),
            )
            .map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))
}
