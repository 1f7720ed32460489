//! MCAP logging in Foxglove's JSON message encoding, so that Foxglove opens the file directly
//! and plots it without custom schemas: link poses as `foxglove.FrameTransforms` (one message
//! per instant), scenes and paths as `foxglove.SceneUpdate` (primitives for robot and obstacle
//! shapes, triangle lists for mesh links), point clouds as `foxglove.PointCloud` (x, y, z as
//! float32, the bytes base64-encoded as JSON encoding requires) and joint states as
//! `foxglove.JointStates`.
//!
//! The JSON schemas in `schemas/` are made from Foxglove's published message definitions by
//! `scripts/foxglove_schemas.py`; the tests check them against those definitions and every
//! logged message against them. Quaternions are written `(x, y, z, w)`. A log's times are the
//! wall-clock time at which the log was created plus the experiment's time `t` (s), so
//! Foxglove shows the day the log was made; log time, publish time and every message
//! timestamp agree.

use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use nalgebra::Isometry3;
use serde_json::{json, Value};

const FRAME_TRANSFORMS: (&str, &str) = (
    "foxglove.FrameTransforms",
    include_str!("schemas/foxglove.FrameTransforms.json"),
);
const SCENE_UPDATE: (&str, &str) = (
    "foxglove.SceneUpdate",
    include_str!("schemas/foxglove.SceneUpdate.json"),
);
const POINT_CLOUD: (&str, &str) = (
    "foxglove.PointCloud",
    include_str!("schemas/foxglove.PointCloud.json"),
);
const JOINT_STATES: (&str, &str) = (
    "foxglove.JointStates",
    include_str!("schemas/foxglove.JointStates.json"),
);

/// `foxglove.PackedElementField` numeric type FLOAT32.
const FLOAT32: u32 = 7;

/// An MCAP file being written (see the module docs).
pub struct McapLog {
    writer: mcap::Writer<BufWriter<File>>,
    schemas: HashMap<&'static str, u16>,
    channels: HashMap<String, u16>,
    sequence: u32,
    /// Wall-clock time of `t = 0`, ns since the Unix epoch.
    epoch_ns: u64,
}

/// A pose as Foxglove's `{position, orientation}`.
pub fn pose_json(p: &Isometry3<f64>) -> Value {
    let t = p.translation.vector;
    let q = p.rotation.coords;
    json!({"position": {"x": t.x, "y": t.y, "z": t.z}, "orientation": {"x": q.x, "y": q.y, "z": q.z, "w": q.w}})
}

impl McapLog {
    /// Creates (or truncates) the file; `t = 0` is now.
    pub fn create(path: &Path) -> Result<Self, String> {
        let file = File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let writer = mcap::Writer::new(BufWriter::new(file))
            .map_err(|e| format!("{}: {e}", path.display()))?;
        let epoch_ns = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_millis() as u64 * 1_000_000);
        Ok(Self {
            writer,
            schemas: HashMap::new(),
            channels: HashMap::new(),
            sequence: 0,
            epoch_ns,
        })
    }

    /// The log time (ns since the Unix epoch) of experiment time `t` (s, clamped at 0).
    fn nanos(&self, t: f64) -> u64 {
        self.epoch_ns + (t.max(0.0) * 1e9).round() as u64
    }

    /// The `{sec, nsec}` timestamp of experiment time `t`.
    pub fn stamp(&self, t: f64) -> Value {
        let ns = self.nanos(t);
        json!({"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000})
    }

    fn channel(
        &mut self,
        topic: &str,
        (schema_name, schema): (&'static str, &str),
    ) -> Result<u16, String> {
        if let Some(&id) = self.channels.get(topic) {
            return Ok(id);
        }
        let schema_id = match self.schemas.get(schema_name) {
            Some(&id) => id,
            None => {
                let id = self
                    .writer
                    .add_schema(schema_name, "jsonschema", schema.as_bytes())
                    .map_err(|e| e.to_string())?;
                self.schemas.insert(schema_name, id);
                id
            }
        };
        let id = self
            .writer
            .add_channel(schema_id, topic, "json", &BTreeMap::new())
            .map_err(|e| e.to_string())?;
        self.channels.insert(topic.to_string(), id);
        Ok(id)
    }

    fn write(
        &mut self,
        topic: &str,
        schema: (&'static str, &str),
        t: f64,
        message: &Value,
    ) -> Result<(), String> {
        let channel_id = self.channel(topic, schema)?;
        let nanos = self.nanos(t);
        self.sequence += 1;
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: self.sequence,
            log_time: nanos,
            publish_time: nanos,
        };
        let data = serde_json::to_vec(message).map_err(|e| e.to_string())?;
        self.writer
            .write_to_known_channel(&header, &data)
            .map_err(|e| e.to_string())
    }

    /// One `foxglove.FrameTransforms` on topic `/tf`: the pose of every child frame in
    /// `parent`.
    pub fn frame_transforms(
        &mut self,
        t: f64,
        parent: &str,
        children: &[(&str, Isometry3<f64>)],
    ) -> Result<(), String> {
        let stamp = self.stamp(t);
        let transforms: Vec<Value> = children
            .iter()
            .map(|(child, pose)| {
                let tr = pose.translation.vector;
                let q = pose.rotation.coords;
                json!({
                    "timestamp": stamp,
                    "parent_frame_id": parent,
                    "child_frame_id": child,
                    "translation": {"x": tr.x, "y": tr.y, "z": tr.z},
                    "rotation": {"x": q.x, "y": q.y, "z": q.z, "w": q.w},
                })
            })
            .collect();
        self.write(
            "/tf",
            FRAME_TRANSFORMS,
            t,
            &json!({ "transforms": transforms }),
        )
    }

    /// The world poses of every link frame of `robot` at `q`, as [`Self::frame_transforms`].
    pub fn link_poses(
        &mut self,
        t: f64,
        robot: &rotcal_core::Robot,
        q: &[f64],
    ) -> Result<(), String> {
        let poses = robot.link_poses(q).map_err(|e| e.to_string())?;
        let children: Vec<(&str, Isometry3<f64>)> = robot
            .frames()
            .iter()
            .zip(poses)
            .map(|(f, p)| (f.name.as_str(), p))
            .collect();
        self.frame_transforms(t, "world", &children)
    }

    /// A `foxglove.JointStates` on `topic`. `velocity` and `effort` may be empty (not
    /// measured): those fields are then left out.
    pub fn joint_state(
        &mut self,
        topic: &str,
        t: f64,
        names: &[String],
        position: &[f64],
        velocity: &[f64],
        effort: &[f64],
    ) -> Result<(), String> {
        let joints: Vec<Value> = names
            .iter()
            .enumerate()
            .map(|(i, name)| {
                let mut j = json!({"name": name, "position": position[i]});
                if let Some(v) = velocity.get(i) {
                    j["velocity"] = json!(v);
                }
                if let Some(e) = effort.get(i) {
                    j["effort"] = json!(e);
                }
                j
            })
            .collect();
        let message = json!({"timestamp": self.stamp(t), "joints": joints});
        self.write(topic, JOINT_STATES, t, &message)
    }

    /// A `foxglove.SceneUpdate` with the given entities on `topic`.
    pub fn scene_update(
        &mut self,
        topic: &str,
        t: f64,
        entities: Vec<Value>,
    ) -> Result<(), String> {
        let message = json!({"deletions": [], "entities": entities});
        self.write(topic, SCENE_UPDATE, t, &message)
    }

    /// A `foxglove.PointCloud` of `points` (in frame `frame_id`) on `topic`: fields x, y, z as
    /// float32, 12-byte stride.
    pub fn point_cloud(
        &mut self,
        topic: &str,
        t: f64,
        frame_id: &str,
        points: &[nalgebra::Point3<f64>],
    ) -> Result<(), String> {
        use base64::Engine as _;
        let mut data = Vec::with_capacity(12 * points.len());
        for p in points {
            for c in [p.x, p.y, p.z] {
                data.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
        let message = json!({
            "timestamp": self.stamp(t),
            "frame_id": frame_id,
            "pose": pose_json(&Isometry3::identity()),
            "point_stride": 12,
            "fields": [
                {"name": "x", "offset": 0, "type": FLOAT32},
                {"name": "y", "offset": 4, "type": FLOAT32},
                {"name": "z", "offset": 8, "type": FLOAT32},
            ],
            "data": base64::engine::general_purpose::STANDARD.encode(&data),
        });
        self.write(topic, POINT_CLOUD, t, &message)
    }

    /// Closed-loop runs of `robot` along `trajectory`: the robot's scene on `/scene`, the
    /// desired joint states on `/joint_states/desired` and each run's measured states (with
    /// its torques as efforts) on `/joint_states/<name>`, every `stride` samples, and the link
    /// poses of the first run every `2 stride` samples. The runs share one time grid.
    pub fn closed_loop_runs(
        &mut self,
        robot: &rotcal_core::Robot,
        trajectory: &rotcal_core::simulation::JointTrajectory,
        runs: &[(&str, &rotcal_core::simulation::SimulationResult)],
        stride: usize,
    ) -> Result<(), String> {
        let Some((_, first)) = runs.first() else {
            return Ok(());
        };
        let stride = stride.max(1);
        let entities = robot_entities(robot, &self.stamp(0.0));
        self.scene_update("/scene", 0.0, entities)?;
        let n = first.dof();
        let names = &first.joint_names;
        let (mut q, mut v, mut a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for k in (0..first.samples()).step_by(stride) {
            let t = first.time[k];
            trajectory.sample(t, &mut q, &mut v, &mut a);
            self.joint_state("/joint_states/desired", t, names, &q, &v, &[])?;
            let row = k * n..(k + 1) * n;
            for (name, r) in runs {
                if r.samples() > k {
                    self.joint_state(
                        &format!("/joint_states/{name}"),
                        t,
                        names,
                        &r.q[row.clone()],
                        &r.v[row.clone()],
                        &r.tau[row.clone()],
                    )?;
                }
            }
            if k % (2 * stride) == 0 {
                self.link_poses(t, robot, &first.q[row])?;
            }
        }
        Ok(())
    }

    /// Writes the summary and closes the file.
    pub fn finish(mut self) -> Result<(), String> {
        self.writer.finish().map_err(|e| e.to_string())?;
        Ok(())
    }
}

/// A colour as Foxglove's `{r, g, b, a}` (0..1).
pub fn colour(r: f64, g: f64, b: f64, a: f64) -> Value {
    json!({"r": r, "g": g, "b": b, "a": a})
}

/// A scene entity (frame `frame_id`, never expiring, stamped [`McapLog::stamp`]) holding the
/// given primitives, e.g.
/// `[("lines", vec![...]), ("cubes", vec![...])]`.
pub fn entity(
    stamp: &Value,
    frame_id: &str,
    id: &str,
    primitives: Vec<(&str, Vec<Value>)>,
) -> Value {
    let mut e = json!({
        "timestamp": stamp,
        "frame_id": frame_id,
        "id": id,
        "lifetime": {"sec": 0, "nsec": 0},
        "frame_locked": true,
        "metadata": [],
        "arrows": [], "cubes": [], "spheres": [], "cylinders": [],
        "lines": [], "triangles": [], "texts": [], "models": [],
    });
    for (kind, list) in primitives {
        e[kind] = Value::Array(list);
    }
    e
}

/// A `foxglove.LinePrimitive` line strip through `points` (in the entity's frame).
pub fn line_strip(points: &[nalgebra::Point3<f64>], thickness: f64, color: Value) -> Value {
    let pts: Vec<Value> = points
        .iter()
        .map(|p| json!({"x": p.x, "y": p.y, "z": p.z}))
        .collect();
    json!({
        "type": 0,
        "pose": pose_json(&Isometry3::identity()),
        "thickness": thickness,
        "scale_invariant": false,
        "points": pts,
        "color": color,
        "colors": [],
        "indices": [],
    })
}

/// Foxglove primitives `(kind, primitive)` of one shape at `origin` (in the entity's frame):
/// boxes as cubes, spheres, cylinders and hexagonal prisms as cylinders, capsules as a
/// cylinder with two end spheres, meshes (STL, OBJ, Collada, PLY, scaled) as indexed triangle
/// lists. Convex hulls, and meshes whose file cannot be read, are left out.
pub fn shape_primitives(
    shape: &rotcal_core::model::Shape,
    origin: &Isometry3<f64>,
    color: &Value,
) -> Vec<(&'static str, Value)> {
    use rotcal_core::model::Shape;
    let pose = pose_json(origin);
    let ball = |centre: &Isometry3<f64>, d: f64| json!({"pose": pose_json(centre), "size": {"x": d, "y": d, "z": d}, "color": color});
    let cylinder = |d: f64, length: f64| json!({"pose": pose, "size": {"x": d, "y": d, "z": length}, "bottom_scale": 1.0, "top_scale": 1.0, "color": color});
    match shape {
        Shape::Box { size } => vec![(
            "cubes",
            json!({"pose": pose, "size": {"x": size.x, "y": size.y, "z": size.z}, "color": color}),
        )],
        Shape::Sphere { radius } => vec![("spheres", ball(origin, 2.0 * radius))],
        Shape::Cylinder { radius, length } => vec![("cylinders", cylinder(2.0 * radius, *length))],
        Shape::Capsule { radius, length } => {
            let mut out = vec![("cylinders", cylinder(2.0 * radius, *length))];
            for end in [-0.5 * length, 0.5 * length] {
                let cap = origin * nalgebra::Translation3::new(0.0, 0.0, end);
                out.push(("spheres", ball(&cap, 2.0 * radius)));
            }
            out
        }
        Shape::HexagonalPrism {
            circumradius,
            height,
        } => vec![("cylinders", cylinder(2.0 * circumradius, *height))],
        Shape::Mesh { path, scale, .. } => match rotcal_core::mesh::TriMesh::read(path) {
            Ok(mesh) => vec![(
                "triangles",
                triangle_list(&mesh.scaled(scale), origin, color),
            )],
            Err(_) => Vec::new(),
        },
        Shape::ConvexHull { .. } => Vec::new(),
    }
}

/// A `foxglove.TriangleListPrimitive` of `mesh` at `origin`: shared vertices and indices.
pub fn triangle_list(
    mesh: &rotcal_core::mesh::TriMesh,
    origin: &Isometry3<f64>,
    color: &Value,
) -> Value {
    let points: Vec<Value> = mesh
        .vertices()
        .iter()
        .map(|p| json!({"x": p.x, "y": p.y, "z": p.z}))
        .collect();
    let indices: Vec<u32> = mesh.triangles().iter().flatten().copied().collect();
    json!({"pose": pose_json(origin), "points": points, "color": color, "colors": [], "indices": indices})
}

/// Primitives grouped by kind, in the form [`entity`] takes.
pub fn by_kind(primitives: Vec<(&'static str, Value)>) -> Vec<(&'static str, Vec<Value>)> {
    let mut groups: Vec<(&'static str, Vec<Value>)> = Vec::new();
    for (kind, p) in primitives {
        match groups.iter_mut().find(|(k, _)| *k == kind) {
            Some((_, list)) => list.push(p),
            None => groups.push((kind, vec![p])),
        }
    }
    groups
}

/// Foxglove scene entities for a robot: one frame-locked entity per link (frame id = link
/// name, so `/tf` moves it) with the primitives of [`shape_primitives`] of the link's visual
/// geometry, or of its collision geometry when it has no visual one.
pub fn robot_entities(robot: &rotcal_core::Robot, stamp: &Value) -> Vec<Value> {
    let colour = colour(0.9, 0.55, 0.1, 0.8);
    let mut out = Vec::new();
    for frame in robot.frames() {
        let geometry = &frame.geometry;
        let shapes = if geometry.visual.is_empty() {
            &geometry.collision
        } else {
            &geometry.visual
        };
        let primitives: Vec<_> = shapes
            .iter()
            .flat_map(|g| shape_primitives(&g.shape, &g.origin, &colour))
            .collect();
        if primitives.is_empty() {
            continue;
        }
        out.push(entity(
            stamp,
            &frame.name,
            &format!("{}/{}", robot.name(), frame.name),
            by_kind(primitives),
        ));
    }
    out
}
