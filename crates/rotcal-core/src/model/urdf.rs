//! Loading URDF files (via `urdf-rs`).
//!
//! Supported: revolute, continuous, prismatic and fixed joints with origins, axes, limits and
//! `<dynamics>` damping/friction; link inertials; collision and visual geometry (box, cylinder,
//! capsule, sphere, mesh). Mimic joints follow their leader by default ([`MimicPolicy::Follow`],
//! Pinocchio's `buildModelFromUrdf(path, mimic=True)`): the robot has one coordinate per
//! independent joint (see [`super::coupling`]). Pinocchio's own default, `mimic=False`, loads
//! them as independent joints; that is [`MimicPolicy::Independent`] here, with a warning naming
//! each. Following is the default because a mechanism described by mimic joints (a
//! palletizer's parallelogram keeping the flange level, a gripper's coupled fingers) has the
//! right poses only when they follow. Floating, planar and spherical joints are rejected with
//! an error naming the joint.
//!
//! Vendor files are loaded as shipped, as Pinocchio loads them: a physically inconsistent
//! inertia (e.g. principal moments off the triangle inequality by a fraction of a percent) is
//! kept with a warning, or repaired ([`InertiaPolicy::Balance`], MuJoCo's `balanceinertia`),
//! or refused ([`InertiaPolicy::Strict`]); non-finite values and negative masses are always
//! errors. A missing visual mesh is only a warning (visuals are never needed to build the
//! model); a missing collision mesh is a warning unless [`MissingMeshPolicy::Error`] is asked.
//!
//! Mesh filenames resolve as follows: `package://NAME/rest` against each search root (as
//! `ROOT/NAME/rest`, or `ROOT/rest` when the root itself is called `NAME`), then against the
//! roots of `ROS_PACKAGE_PATH` the same way and `PREFIX/share/NAME/rest` for each prefix of
//! `AMENT_PREFIX_PATH`, then against the ancestors of the URDF's folder that are called `NAME`;
//! `file://` and absolute paths as they are; relative paths against the URDF's folder.

use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use super::{
    Geometry, Inertia, JointLimits, JointSpec, JointSpecKind, LinkGeometry, LinkSpec, Mimic,
    ModelBuilder, Robot, Shape,
};
use crate::error::{CoreError, Result};
use crate::math::rpy;

/// What to do with a collision mesh file that cannot be found (a missing visual mesh is always
/// dropped with a warning).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MissingMeshPolicy {
    /// Fail with [`CoreError::MissingMesh`].
    Error,
    /// Drop that geometry element with a warning, and list it in [`UrdfLoad::skipped_meshes`].
    #[default]
    Skip,
}

/// What to do with a physically inconsistent inertia (not positive semi-definite, or principal
/// moments that violate the triangle inequality).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InertiaPolicy {
    /// Keep it as written, with a warning (as Pinocchio does).
    #[default]
    Warn,
    /// Fail with an error naming the link.
    Strict,
    /// Replace the principal moments by their mean when they are inconsistent, keeping the
    /// principal axes (MuJoCo's `balanceinertia`), with a warning.
    Balance,
}

/// What to do with the `<mimic>` of a movable joint (a fixed joint's is ignored: it has
/// nothing to follow).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MimicPolicy {
    /// The joint follows its leader: one coordinate fewer (Pinocchio's `mimic=True`).
    #[default]
    Follow,
    /// The joint is an independent coordinate, with a warning naming it (Pinocchio's default
    /// `mimic=False`): keeping it equal to `multiplier · leader + offset` is the caller's job.
    Independent,
}

/// Options for loading a URDF.
#[derive(Debug, Clone, Default)]
pub struct UrdfOptions {
    /// Search roots for `package://` paths.
    pub package_dirs: Vec<PathBuf>,
    /// Missing collision-mesh behaviour.
    pub missing_meshes: MissingMeshPolicy,
    /// Inconsistent-inertia behaviour.
    pub inertia: InertiaPolicy,
    /// The tip frame (default: see [`ModelBuilder::build`]).
    pub tip: Option<String>,
    /// Mimic joints follow their leader (default) or are independent.
    pub mimic: MimicPolicy,
}

/// A loaded URDF and what was dropped on the way.
#[derive(Debug, Clone)]
pub struct UrdfLoad {
    /// The compiled model.
    pub robot: Robot,
    /// `link: filename` of every geometry element dropped because its mesh was missing.
    pub skipped_meshes: Vec<String>,
    /// What was accepted with reservations (inconsistent or repaired inertias, missing
    /// meshes, mimic joints loaded as independent), one sentence each; callers should show them to the user.
    pub warnings: Vec<String>,
}

/// Reads and compiles a URDF file.
pub fn load_urdf_file(path: impl AsRef<Path>, options: &UrdfOptions) -> Result<UrdfLoad> {
    let path = path.as_ref();
    let text = crate::files::read_text_file(path, crate::files::MAX_TEXT_FILE_BYTES)
        .map_err(|e| CoreError::from_read(path, e))?;
    load_urdf_str(&text, &path.display().to_string(), path.parent(), options)
}

/// The deepest element nesting a URDF may have (real ones have about 4); deeper text is
/// refused before it reaches the XML parser, whose recursion it would exhaust.
pub const MAX_XML_DEPTH: usize = 256;

/// The nesting depth of `text`'s elements when it exceeds `limit` (`None` otherwise). A small
/// scanner: comments, CDATA, processing instructions and declarations are skipped, quoted
/// attribute values may hold `>`, and `<a/>` does not nest.
fn xml_depth_over(text: &str, limit: usize) -> Option<usize> {
    let bytes = text.as_bytes();
    let mut depth = 0usize;
    let mut i = 0;
    while let Some(offset) = bytes[i..].iter().position(|&b| b == b'<') {
        i += offset;
        let rest = &text[i..];
        let skip_to = |end: &str| rest.find(end).map(|k| i + k + end.len());
        let next = if rest.starts_with("<!--") {
            skip_to("-->")
        } else if rest.starts_with("<![CDATA[") {
            skip_to("]]>")
        } else if rest.starts_with("<?") {
            skip_to("?>")
        } else if rest.starts_with("<!") {
            skip_to(">")
        } else {
            // A tag: find its end outside quotes.
            let mut quote = None;
            let mut end = None;
            for (k, &b) in rest.as_bytes().iter().enumerate().skip(1) {
                match (quote, b) {
                    (None, b'"' | b'\'') => quote = Some(b),
                    (Some(q), _) if b == q => quote = None,
                    (None, b'>') => {
                        end = Some(k);
                        break;
                    }
                    _ => {}
                }
            }
            let k = end?;
            if rest.starts_with("</") {
                depth = depth.saturating_sub(1);
            } else if rest.as_bytes()[k - 1] != b'/' {
                depth += 1;
                if depth > limit {
                    return Some(depth);
                }
            }
            Some(i + k + 1)
        };
        i = next?;
    }
    None
}

/// Compiles URDF text. `base_dir` is the folder relative mesh paths are resolved against.
pub fn load_urdf_str(
    text: &str,
    source_name: &str,
    base_dir: Option<&Path>,
    options: &UrdfOptions,
) -> Result<UrdfLoad> {
    let err = |message: String| CoreError::Urdf {
        source_name: source_name.to_string(),
        message,
    };
    if let Some(depth) = xml_depth_over(text, MAX_XML_DEPTH) {
        return Err(err(format!(
            "elements nested deeper than {MAX_XML_DEPTH} levels (at least {depth}): not a URDF"
        )));
    }
    let urdf = urdf_rs::read_from_string(text).map_err(|e| err(format!("malformed URDF: {e}")))?;
    let mut builder = ModelBuilder::new(urdf.name.clone());
    let mut skipped = Vec::new();
    let mut warnings = Vec::new();
    for link in &urdf.links {
        let inertia = convert_inertial(&link.inertial, options.inertia)
            .map_err(|m| err(format!("link '{}': {m}", link.name)))?;
        if let Some(w) = inertia.1 {
            warnings.push(format!("link '{}': {w}", link.name));
        }
        let inertia = inertia.0;
        let mut geometry = LinkGeometry::default();
        let collision = link
            .collision
            .iter()
            .map(|c| (&c.name, &c.origin, &c.geometry, false));
        let visual = link
            .visual
            .iter()
            .map(|v| (&v.name, &v.origin, &v.geometry, true));
        for (name, origin, shape, visual) in collision.chain(visual) {
            // Visual meshes are never needed to build the model.
            let policy = if visual {
                MissingMeshPolicy::Skip
            } else {
                options.missing_meshes
            };
            let kind = if visual { "visual" } else { "collision" };
            match convert_geometry(
                &link.name,
                name.clone(),
                origin,
                shape,
                base_dir,
                options,
                policy,
            ) {
                Ok(g) if visual => geometry.visual.push(g),
                Ok(g) => geometry.collision.push(g),
                Err(Skipped(what)) => {
                    warnings.push(format!("{kind} mesh not found, geometry dropped: {what}"));
                    skipped.push(what);
                }
                Err(Failed(e)) => return Err(e),
            }
        }
        builder.link(LinkSpec {
            name: link.name.clone(),
            inertia,
            geometry,
        });
    }
    for j in &urdf.joints {
        let kind = match j.joint_type {
            urdf_rs::JointType::Fixed => JointSpecKind::Fixed,
            urdf_rs::JointType::Revolute => JointSpecKind::Revolute,
            urdf_rs::JointType::Continuous => JointSpecKind::Continuous,
            urdf_rs::JointType::Prismatic => JointSpecKind::Prismatic,
            ref other => {
                return Err(err(format!(
                    "joint '{}' has unsupported type {other:?} (revolute, continuous, prismatic, fixed)",
                    j.name
                )))
            }
        };
        // A fixed joint does not move, so its <mimic> has nothing to follow.
        if let Some(m) = j.mimic.as_ref().filter(|_| kind != JointSpecKind::Fixed) {
            let (multiplier, offset) = (m.multiplier.unwrap_or(1.0), m.offset.unwrap_or(0.0));
            match options.mimic {
                MimicPolicy::Follow => {
                    builder.mimic(Mimic {
                        joint: j.name.clone(),
                        leader: m.joint.clone(),
                        multiplier,
                        offset,
                    });
                }
                MimicPolicy::Independent => warnings.push(format!(
                    "joint '{}' mimics '{}' (multiplier {multiplier}, offset {offset}): loaded as \
                     an independent joint (mimic joints not followed); keep it equal to \
                     multiplier · leader + offset yourself",
                    j.name, m.joint
                )),
            }
        }
        let l = &j.limit;
        // A revolute or prismatic joint without <limit> position bounds (both zero) is treated as
        // unbounded, as Pinocchio does.
        let (lower, upper) = if l.lower == 0.0 && l.upper == 0.0 {
            (f64::NEG_INFINITY, f64::INFINITY)
        } else {
            (l.lower, l.upper)
        };
        let positive_or_inf = |v: f64| if v > 0.0 { v } else { f64::INFINITY };
        let (damping, friction) = j
            .dynamics
            .as_ref()
            .map(|d| (d.damping, d.friction))
            .unwrap_or((0.0, 0.0));
        builder.joint(JointSpec {
            name: j.name.clone(),
            kind,
            parent: j.parent.link.clone(),
            child: j.child.link.clone(),
            origin: pose(&j.origin).map_err(|m| err(format!("joint '{}': {m}", j.name)))?,
            axis: Vector3::from(j.axis.xyz.0),
            limits: JointLimits {
                lower,
                upper,
                velocity: positive_or_inf(l.velocity),
                effort: positive_or_inf(l.effort),
            },
            damping,
            friction,
        });
    }
    if let Some(tip) = &options.tip {
        builder.tip(tip.clone());
    }
    let robot = builder.build().map_err(|e| match e {
        CoreError::InvalidModel(m) => err(m),
        other => other,
    })?;
    Ok(UrdfLoad {
        robot,
        skipped_meshes: skipped,
        warnings,
    })
}

impl Robot {
    /// Loads a URDF file with default options plus the given `package://` search roots
    /// (missing meshes and inconsistent inertias are accepted; their warnings are dropped).
    /// See [`load_urdf_file`] for full control and the warnings.
    pub fn from_urdf_file(path: impl AsRef<Path>, package_dirs: &[PathBuf]) -> Result<Robot> {
        let options = UrdfOptions {
            package_dirs: package_dirs.to_vec(),
            ..UrdfOptions::default()
        };
        Ok(load_urdf_file(path, &options)?.robot)
    }
}

enum GeometryOutcome {
    Skipped(String),
    Failed(CoreError),
}
use GeometryOutcome::{Failed, Skipped};

fn pose(p: &urdf_rs::Pose) -> std::result::Result<Isometry3<f64>, String> {
    let (x, r) = (p.xyz.0, p.rpy.0);
    if x.iter().chain(r.iter()).any(|v| !v.is_finite()) {
        return Err("origin has non-finite values".into());
    }
    Ok(Isometry3::from_parts(
        Translation3::new(x[0], x[1], x[2]),
        UnitQuaternion::from_rotation_matrix(&rpy(r[0], r[1], r[2])),
    ))
}

/// The inertia of a link (None when it has no mass and no inertia) and, if it was accepted
/// with reservations under `policy`, the warning.
fn convert_inertial(
    i: &urdf_rs::Inertial,
    policy: InertiaPolicy,
) -> std::result::Result<(Option<Inertia>, Option<String>), String> {
    let t = &i.inertia;
    let comps = [t.ixx, t.iyy, t.izz, t.ixy, t.ixz, t.iyz];
    if i.mass.value == 0.0 && comps.iter().all(|v| *v == 0.0) {
        return Ok((None, None));
    }
    let origin = pose(&i.origin)?;
    let (local, warning) = match Inertia::from_components(i.mass.value, Vector3::zeros(), comps) {
        Ok(local) => (local, None),
        Err(e) => {
            let written = Inertia::from_components_unchecked(i.mass.value, Vector3::zeros(), comps);
            if policy == InertiaPolicy::Strict || written.check_finite_and_mass().is_err() {
                return Err(format!("inertial: {e}"));
            }
            if policy == InertiaPolicy::Balance {
                let balanced = written.balanced();
                balanced
                    .validate()
                    .map_err(|e2| format!("inertial: {e}; balancing does not repair it ({e2})"))?;
                (
                    balanced,
                    Some(format!(
                        "inertial: {e}; principal moments replaced by their mean"
                    )),
                )
            } else {
                (written, Some(format!("inertial: {e}; kept as written")))
            }
        }
    };
    Ok((
        Some(local.transformed(&crate::math::to_matrix_isometry(&origin))),
        warning,
    ))
}

fn convert_geometry(
    link: &str,
    name: Option<String>,
    origin: &urdf_rs::Pose,
    geometry: &urdf_rs::Geometry,
    base_dir: Option<&Path>,
    options: &UrdfOptions,
    missing: MissingMeshPolicy,
) -> std::result::Result<Geometry, GeometryOutcome> {
    let invalid = |m: String| {
        Failed(CoreError::InvalidModel(format!(
            "link '{link}' geometry: {m}"
        )))
    };
    let positive = |v: f64, what: &str| {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(invalid(format!("{what} must be positive, got {v}")))
        }
    };
    let shape = match geometry {
        urdf_rs::Geometry::Box { size } => {
            for &s in size.0.iter() {
                positive(s, "box size")?;
            }
            Shape::Box {
                size: Vector3::from(size.0),
            }
        }
        urdf_rs::Geometry::Cylinder { radius, length } => Shape::Cylinder {
            radius: positive(*radius, "cylinder radius")?,
            length: positive(*length, "cylinder length")?,
        },
        urdf_rs::Geometry::Capsule { radius, length } => Shape::Capsule {
            radius: positive(*radius, "capsule radius")?,
            length: positive(*length, "capsule length")?,
        },
        urdf_rs::Geometry::Sphere { radius } => Shape::Sphere {
            radius: positive(*radius, "sphere radius")?,
        },
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let candidates = mesh_candidates(filename, base_dir, &options.package_dirs);
            let found = candidates.iter().find(|p| p.is_file()).cloned();
            let path = match (found, missing) {
                (Some(p), _) => p,
                (None, MissingMeshPolicy::Skip) => {
                    return Err(Skipped(format!("{link}: {filename}")))
                }
                (None, MissingMeshPolicy::Error) => {
                    let searched: Vec<String> =
                        candidates.iter().map(|p| p.display().to_string()).collect();
                    return Err(Failed(CoreError::MissingMesh {
                        link: link.to_string(),
                        filename: filename.clone(),
                        searched: if searched.is_empty() {
                            "no search root matches; pass package_dirs".into()
                        } else {
                            searched.join(", ")
                        },
                    }));
                }
            };
            let scale = scale
                .map(|s| Vector3::from(s.0))
                .unwrap_or_else(|| Vector3::repeat(1.0));
            if scale.iter().any(|v| !v.is_finite() || *v == 0.0) {
                return Err(invalid(format!(
                    "mesh '{filename}' has a zero or non-finite scale"
                )));
            }
            Shape::Mesh {
                path,
                filename: filename.clone(),
                scale,
            }
        }
    };
    Ok(Geometry {
        name,
        origin: pose(origin).map_err(invalid)?,
        shape,
    })
}

/// Candidate files for a mesh filename, in search order.
pub fn mesh_candidates(
    filename: &str,
    base_dir: Option<&Path>,
    package_dirs: &[PathBuf],
) -> Vec<PathBuf> {
    if let Some(rest) = filename.strip_prefix("package://") {
        let (package, inner) = rest.split_once('/').unwrap_or((rest, ""));
        let mut out = Vec::new();
        let ros_roots = env_paths("ROS_PACKAGE_PATH");
        for root in package_dirs.iter().chain(&ros_roots) {
            out.push(root.join(package).join(inner));
            if root.file_name().is_some_and(|n| n == package) {
                out.push(root.join(inner));
            }
        }
        for prefix in env_paths("AMENT_PREFIX_PATH") {
            out.push(prefix.join("share").join(package).join(inner));
        }
        if let Some(dir) = base_dir {
            for ancestor in dir.ancestors() {
                if ancestor.file_name().is_some_and(|n| n == package) {
                    out.push(ancestor.join(inner));
                }
            }
        }
        let mut seen = std::collections::HashSet::new();
        out.retain(|p| seen.insert(p.clone()));
        out
    } else if let Some(abs) = filename.strip_prefix("file://") {
        vec![PathBuf::from(abs)]
    } else {
        let p = Path::new(filename);
        if p.is_absolute() {
            vec![p.to_path_buf()]
        } else {
            vec![base_dir.unwrap_or(Path::new(".")).join(p)]
        }
    }
}

/// The folders of a `:`-separated (`;` on Windows) path list in the environment.
fn env_paths(var: &str) -> Vec<PathBuf> {
    std::env::var_os(var)
        .map(|v| {
            std::env::split_paths(&v)
                .filter(|p| !p.as_os_str().is_empty())
                .collect()
        })
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nesting_depth_is_measured_outside_comments_and_quotes() {
        let ok = r#"<?xml version="1.0"?><!-- <a><a><a> --><robot name="x>"><link name="a"/><![CDATA[<b><b>]]></robot>"#;
        assert_eq!(xml_depth_over(ok, 1), None);
        assert_eq!(xml_depth_over("<a><b><c/></b></a>", 2), None);
        assert_eq!(xml_depth_over("<a><b><c></c></b></a>", 2), Some(3));
        // An unterminated tag is left to the XML parser.
        assert_eq!(xml_depth_over("<a><b", 0), Some(1));
    }

    #[test]
    fn a_hugely_nested_file_is_refused_before_parsing() {
        let text = format!(
            "<robot name=\"deep\">{}{}</robot>",
            "<link>".repeat(100_000),
            "</link>".repeat(100_000)
        );
        let e = load_urdf_str(&text, "deep.urdf", None, &UrdfOptions::default()).unwrap_err();
        assert!(e.to_string().contains("nested deeper than 256"), "{e}");
    }
}
