//! Report section and log: rotcal6 moving between two workstations of the paper's cell
//! (`data/scenes/three_workstations.toml`), planned in joint space with the improved RRT over
//! all IK branches of both poses (`rotcal_plan::collision::plan_between_poses`). The log gets
//! the scene, the TCP polyline of the planned path and the motion along it.

use std::fmt::Write as _;
use std::time::Duration;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rotcal_plan::collision::{
    plan_between_poses, three_workstations, ArmSpace, CollisionWorld, ModelOptions,
    RobotCollisionModel,
};
use rotcal_plan::planner::{ImprovedRrt, ImprovedRrtSettings, Limits};
use serde_json::json;

use super::{ReproduceOptions, Section};
use crate::mcap_log::{by_kind, colour, entity, line_strip, shape_primitives, McapLog};

/// Log time at which the planned motion starts (after the CTC run of Table 7).
pub(crate) const START_TIME: f64 = 5.0;
/// Joint speed along the planned path in the log (rad/s, the fastest joint).
const JOINT_SPEED: f64 = 0.6;
/// Radius of the link capsules of the collision model (m).
const CAPSULE_RADIUS: f64 = 0.06;

/// A TCP pose pointing down at `radius` m, azimuth `azimuth_deg`, height `z` m.
fn down_pose(azimuth_deg: f64, radius: f64, z: f64) -> Isometry3<f64> {
    let a = azimuth_deg.to_radians();
    Isometry3::from_parts(
        Translation3::new(radius * a.cos(), radius * a.sin(), z),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a)
            * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::PI),
    )
}

/// The path densified so that no joint moves more than `max_step` rad between states.
fn densify(path: &[[f64; 6]], max_step: f64) -> Vec<[f64; 6]> {
    let mut out = Vec::new();
    for w in path.windows(2) {
        let d = (0..6)
            .map(|j| (w[1][j] - w[0][j]).abs())
            .fold(0.0, f64::max);
        let n = (d / max_step).ceil().max(1.0) as usize;
        for k in 0..n {
            let s = k as f64 / n as f64;
            out.push(std::array::from_fn(|j| w[0][j] + s * (w[1][j] - w[0][j])));
        }
    }
    out.extend(path.last());
    out
}

/// Plans the move and logs it.
pub(crate) fn run(options: &ReproduceOptions, log: &mut McapLog) -> Result<Section, String> {
    let e = |e: rotcal_plan::PlanError| e.to_string();
    let robot = rotcal_core::robots::rotcal6();
    let scene = three_workstations();
    let model = RobotCollisionModel::capsules(&robot, CAPSULE_RADIUS, &ModelOptions::default())
        .map_err(e)?;
    let space = ArmSpace::<6>::new(
        robot.clone(),
        model,
        CollisionWorld::new(&scene).map_err(e)?,
        0.02,
    )
    .map_err(e)?;
    let (start, goal) = (down_pose(-75.0, 0.7, 0.45), down_pose(75.0, 0.7, 0.45));
    let planner = ImprovedRrt {
        settings: ImprovedRrtSettings::paper(0.3),
    };
    let plan = plan_between_poses(
        &space,
        &planner,
        &start,
        &goal,
        &Limits::new(20_000, Duration::from_secs(10)),
        options.seed,
    )
    .map_err(e)?;
    let r = &plan.result;
    if !r.solved {
        return Err(format!(
            "no path between the workstations after {} IK pairs",
            plan.pairs_tried
        ));
    }
    let dense = densify(&r.path, JOINT_SPEED * 0.02);
    let tcp: Vec<Point3<f64>> = dense
        .iter()
        .map(|q| robot.fk(q).map(|p| Point3::from(p.translation.vector)))
        .collect::<Result<_, _>>()
        .map_err(|e| e.to_string())?;

    let obstacle_colour = colour(0.45, 0.55, 0.65, 0.6);
    let primitives = scene
        .iter()
        .flat_map(|o| shape_primitives(&o.shape, &o.origin, &obstacle_colour))
        .collect();
    let stamp = log.stamp(START_TIME);
    let mut entities = vec![entity(
        &stamp,
        "world",
        "three-workstations",
        by_kind(primitives),
    )];
    entities.push(entity(
        &stamp,
        "world",
        "planned-tcp-path",
        vec![(
            "lines",
            vec![line_strip(&tcp, 0.01, colour(0.84, 0.15, 0.16, 1.0))],
        )],
    ));
    log.scene_update("/arm_path/scene", START_TIME, entities)?;
    // The motion at constant joint speed: densified states 0.02 s apart.
    let names: Vec<String> = robot.joint_names().into_iter().map(str::to_owned).collect();
    for (k, q) in dense.iter().enumerate() {
        let t = START_TIME + 0.02 * k as f64;
        log.joint_state("/joint_states/planned", t, &names, q, &[], &[])?;
        if k % 2 == 0 {
            log.link_poses(t, &robot, q)?;
        }
    }
    let duration = 0.02 * dense.len().saturating_sub(1) as f64;
    let length: f64 = tcp.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    let mut md = String::new();
    let _ = writeln!(md, "## Arm path between two workstations\n");
    let _ = writeln!(
        md,
        "rotcal6 (links as {:.0} mm capsules) moves its TCP, pointing down, from 0.45 m above the workstation at −75° \
         to the one at +75° of the three-workstation cell (`data/scenes/three_workstations.toml`), planned in joint \
         space by the improved RRT over all IK branches of both poses ({} pair(s) tried): {} path states, joint-space \
         length {:.3} rad, {} tree nodes, TCP path {:.3} m. In the log from t = {START_TIME} s: the scene and the TCP \
         polyline on `/arm_path/scene`, the motion on `/tf` and `/joint_states/planned` ({duration:.1} s at \
         {JOINT_SPEED} rad/s).\n",
        CAPSULE_RADIUS * 1e3,
        plan.pairs_tried,
        r.path.len(),
        r.cost,
        r.tree_nodes,
        length
    );
    Ok(Section {
        name: "arm_path",
        markdown: md,
        json: json!({
            "solved": r.solved, "cost_rad": r.cost, "tree_nodes": r.tree_nodes,
            "path": r.path, "start_q": plan.start_q, "goal_q": plan.goal_q,
            "pairs_tried": plan.pairs_tried, "tcp_length_m": length,
            "logged_states": dense.len(),
        }),
    })
}
