//! `rotcal pose`: find a part in a depth scan (PLY or PCD, camera frame) and write its pose,
//! the self-check and the scores as JSON.

use std::path::{Path, PathBuf};

use clap::Args;
use rotcal_calib::pointcloud::registration::{PipelineOptions, TemplateOptions};
use rotcal_calib::pointcloud::{
    estimate_pose, read_scan, LengthUnit, PointCloud, Template, TriangleMesh,
};
use serde_json::{json, Value};

use super::output::{check_writable, in_file, print_line, write_new};

/// Arguments of `rotcal pose`.
#[derive(Debug, Args)]
pub struct PoseArgs {
    /// The scan: a PLY or PCD point cloud in the camera frame (camera at the origin, +z).
    #[arg(long)]
    scene: PathBuf,
    /// The part: an STL mesh, or a PLY/PCD model cloud with outward normals.
    #[arg(long)]
    model: PathBuf,
    /// Length unit of the scene file (m or mm).
    #[arg(long, default_value = "m")]
    unit: String,
    /// Length unit of the model file (default: that of the scene).
    #[arg(long)]
    model_unit: Option<String>,
    /// Seed of the random stages.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Where to write the result (JSON; pose in m, camera ← part).
    #[arg(long)]
    out: PathBuf,
    /// Overwrite `--out` if it exists.
    #[arg(long)]
    force: bool,
}

/// Runs `rotcal pose`.
pub fn run(args: PoseArgs) -> Result<(), String> {
    check_writable(&args.out, args.force)?;
    let unit = LengthUnit::parse(&args.unit).map_err(|e| e.to_string())?;
    let model_unit = match &args.model_unit {
        Some(u) => LengthUnit::parse(u).map_err(|e| e.to_string())?,
        None => unit,
    };
    let scene = read_scan(&args.scene, unit).map_err(in_file(&args.scene))?;
    let template = load_template(&args.model, model_unit)?;
    let mut options = PipelineOptions::for_template(&template);
    options.sac_ia.seed = args.seed;
    if let Some(p) = options.plane.as_mut() {
        p.seed = args.seed;
    }
    let reg = estimate_pose(&scene.cloud, &template, &options).map_err(|e| e.to_string())?;
    let rows = |p: &nalgebra::Isometry3<f64>| -> Value {
        let m = p.to_homogeneous();
        json!((0..4)
            .map(|r| (0..4).map(|c| m[(r, c)]).collect::<Vec<_>>())
            .collect::<Vec<_>>())
    };
    let v = &reg.visibility;
    let report = json!({
        "pose": rows(&reg.pose),
        "success": reg.success,
        "score": v.score(),
        "coverage": v.coverage(),
        "violation": v.violation(),
        "occlusion": v.occlusion(),
        "fitness": reg.fitness,
        "inlier_rmse": reg.inlier_rmse,
        "ambiguous": reg.ambiguity.is_some(),
        "symmetric_rival": reg.ambiguity.is_some_and(|a| a.symmetric),
        "equivalent_poses": reg.equivalent_poses.iter().map(rows).collect::<Vec<_>>(),
        "symmetry_axis": reg.symmetry_axis.map(|(p, d)| json!({
            "point": [p.x, p.y, p.z],
            "direction": [d.x, d.y, d.z],
        })),
        "hypotheses": reg.hypotheses.iter().map(|h| json!({
            "pose": rows(&h.pose),
            "score": h.visibility.score(),
            "coverage": h.visibility.coverage(),
            "fitness": h.fitness,
            "inlier_rmse": h.inlier_rmse,
        })).collect::<Vec<_>>(),
        "seconds": {
            "preprocess": reg.times.preprocess,
            "features": reg.times.features,
            "coarse": reg.times.coarse,
            "refine": reg.times.refine,
            "finish": reg.times.finish,
        },
        "scene_points": scene.cloud.len(),
        "dropped_points": scene.dropped,
    });
    let text = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
    write_new(&args.out, &(text + "\n"), args.force)?;
    print_line(&format!(
        "{}: success {}, score {:.3}, fitness {:.3}, inlier RMSE {:.3} mm",
        args.out.display(),
        reg.success,
        v.score(),
        reg.fitness,
        reg.inlier_rmse * 1e3
    ))?;
    Ok(())
}

/// A template from an STL, OBJ or Collada mesh or a PLY/PCD model cloud with normals, sized by
/// the part.
fn load_template(path: &Path, unit: LengthUnit) -> Result<Template, String> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let s = unit.to_metres();
    let e = |e: rotcal_calib::CalibError| format!("'{}': {e}", path.display());
    if matches!(ext.as_deref(), Some("stl" | "obj" | "dae")) {
        let raw = TriangleMesh::read(path).map_err(e)?;
        let mesh = TriangleMesh::new(
            raw.vertices().iter().map(|p| p * s).collect(),
            raw.triangles().to_vec(),
        )
        .map_err(e)?;
        let options = TemplateOptions::for_part(mesh.vertices()).map_err(e)?;
        return Template::from_mesh(&mesh, &options).map_err(e);
    }
    let model: PointCloud = read_scan(path, unit).map_err(e)?.cloud;
    if model.normals().is_none() {
        return Err(format!(
            "'{}': a model cloud needs normals (or give an STL mesh)",
            path.display()
        ));
    }
    let options = TemplateOptions::for_part(model.points()).map_err(e)?;
    Template::from_cloud(&model, &options).map_err(e)
}
