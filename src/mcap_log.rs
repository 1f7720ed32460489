//! MCAP logging in Foxglove's JSON message encoding, so that Foxglove opens the file directly:
//! link poses as `foxglove.FrameTransform`, scenes and paths as `foxglove.SceneUpdate`, point
//! clouds as `foxglove.PointCloud` (x, y, z as float32, the bytes base64-encoded as JSON
//! encoding requires), joint states as `rotcal.JointState` (name, position, velocity, effort
//! arrays).
//!
//! Quaternions are written `(x, y, z, w)`; times are seconds from the start of the log.

use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use nalgebra::Isometry3;
use serde_json::{json, Value};

/// JSON Schema of `foxglove.FrameTransform`.
const FRAME_TRANSFORM_SCHEMA: &str = r#"{"title":"foxglove.FrameTransform","type":"object","properties":{"timestamp":{"type":"object","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0}}},"parent_frame_id":{"type":"string"},"child_frame_id":{"type":"string"},"translation":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}},"rotation":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}}}}"#;

/// JSON Schema of `foxglove.SceneUpdate` (the parts rotcal writes: cubes, spheres, cylinders,
/// line strips).
const SCENE_UPDATE_SCHEMA: &str = r#"{"title":"foxglove.SceneUpdate","type":"object","properties":{"deletions":{"type":"array"},"entities":{"type":"array","items":{"type":"object","properties":{"timestamp":{"type":"object"},"frame_id":{"type":"string"},"id":{"type":"string"},"lifetime":{"type":"object"},"frame_locked":{"type":"boolean"},"metadata":{"type":"array"},"arrows":{"type":"array"},"cubes":{"type":"array"},"spheres":{"type":"array"},"cylinders":{"type":"array"},"lines":{"type":"array"},"triangles":{"type":"array"},"texts":{"type":"array"},"models":{"type":"array"}}}}}}"#;

/// JSON Schema of `foxglove.PointCloud`.
const POINT_CLOUD_SCHEMA: &str = r#"{"title":"foxglove.PointCloud","type":"object","properties":{"timestamp":{"type":"object","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0}}},"frame_id":{"type":"string"},"pose":{"type":"object","properties":{"position":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}},"orientation":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}}}},"point_stride":{"type":"integer","minimum":0},"fields":{"type":"array","items":{"type":"object","properties":{"name":{"type":"string"},"offset":{"type":"integer","minimum":0},"type":{"type":"integer"}}}},"data":{"type":"string","contentEncoding":"base64"}}}"#;

/// `foxglove.NumericType` FLOAT32.
const FLOAT32: u32 = 7;

/// JSON Schema of rotcal's joint state message.
const JOINT_STATE_SCHEMA: &str = r#"{"title":"rotcal.JointState","type":"object","properties":{"timestamp":{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"name":{"type":"array","items":{"type":"string"}},"position":{"type":"array","items":{"type":"number"}},"velocity":{"type":"array","items":{"type":"number"}},"effort":{"type":"array","items":{"type":"number"}}}}"#;

/// An MCAP file being written.
pub struct McapLog {
    writer: mcap::Writer<BufWriter<File>>,
    schemas: HashMap<&'static str, u16>,
    channels: HashMap<String, u16>,
    sequence: u32,
}

/// A `{sec, nsec}` timestamp.
pub fn timestamp(t: f64) -> Value {
    let t = t.max(0.0);
    let sec = t.floor();
    json!({"sec": sec as u64, "nsec": ((t - sec) * 1e9).round().min(999_999_999.0) as u64})
}

/// A pose as Foxglove's `{position, orientation}`.
pub fn pose_json(p: &Isometry3<f64>) -> Value {
    let t = p.translation.vector;
    let q = p.rotation.coords;
    json!({"position": {"x": t.x, "y": t.y, "z": t.z}, "orientation": {"x": q.x, "y": q.y, "z": q.z, "w": q.w}})
}

impl McapLog {
    /// Creates (or truncates) the file.
    pub fn create(path: &Path) -> Result<Self, String> {
        let file = File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let writer = mcap::Writer::new(BufWriter::new(file))
            .map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(Self {
            writer,
            schemas: HashMap::new(),
            channels: HashMap::new(),
            sequence: 0,
        })
    }

    fn channel(
        &mut self,
        topic: &str,
        schema_name: &'static str,
        schema: &str,
    ) -> Result<u16, String> {
        if let Some(id) = self.channels.get(topic) {
            return Ok(*id);
        }
        let schema_id = match self.schemas.get(schema_name) {
            Some(id) => *id,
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
        schema_name: &'static str,
        schema: &str,
        t: f64,
        message: &Value,
    ) -> Result<(), String> {
        let channel_id = self.channel(topic, schema_name, schema)?;
        let nanos = (t.max(0.0) * 1e9).round() as u64;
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

    /// One `foxglove.FrameTransform` per child frame on topic `/tf`.
    pub fn frame_transforms(
        &mut self,
        t: f64,
        parent: &str,
        children: &[(&str, Isometry3<f64>)],
    ) -> Result<(), String> {
        for (child, pose) in children {
            let tr = pose.translation.vector;
            let q = pose.rotation.coords;
            let message = json!({
                "timestamp": timestamp(t),
                "parent_frame_id": parent,
                "child_frame_id": child,
                "translation": {"x": tr.x, "y": tr.y, "z": tr.z},
                "rotation": {"x": q.x, "y": q.y, "z": q.z, "w": q.w},
            });
            self.write(
                "/tf",
                "foxglove.FrameTransform",
                FRAME_TRANSFORM_SCHEMA,
                t,
                &message,
            )?;
        }
        Ok(())
    }

    /// A `rotcal.JointState` on `topic`.
    pub fn joint_state(
        &mut self,
        topic: &str,
        t: f64,
        names: &[String],
        position: &[f64],
        velocity: &[f64],
        effort: &[f64],
    ) -> Result<(), String> {
        let message = json!({
            "timestamp": timestamp(t),
            "name": names,
            "position": position,
            "velocity": velocity,
            "effort": effort,
        });
        self.write(topic, "rotcal.JointState", JOINT_STATE_SCHEMA, t, &message)
    }

    /// A `foxglove.SceneUpdate` with the given entities on `topic`.
    pub fn scene_update(
        &mut self,
        topic: &str,
        t: f64,
        entities: Vec<Value>,
    ) -> Result<(), String> {
        let message = json!({"deletions": [], "entities": entities});
        self.write(
            topic,
            "foxglove.SceneUpdate",
            SCENE_UPDATE_SCHEMA,
            t,
            &message,
        )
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
            "timestamp": timestamp(t),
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
        self.write(
            topic,
            "foxglove.PointCloud",
            POINT_CLOUD_SCHEMA,
            t,
            &message,
        )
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

/// A scene entity (frame `frame_id`, never expiring) holding the given primitives, e.g.
/// `[("lines", vec![...]), ("cubes", vec![...])]`.
pub fn entity(t: f64, frame_id: &str, id: &str, primitives: Vec<(&str, Vec<Value>)>) -> Value {
    let mut e = json!({
        "timestamp": timestamp(t),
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
/// cylinder with two end spheres. Meshes and convex hulls have no primitive and are left out.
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
        Shape::ConvexHull { .. } | Shape::Mesh { .. } => Vec::new(),
    }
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

/// Foxglove scene entities for a robot's collision geometry: one frame-locked entity per link
/// (frame id = link name, so `/tf` moves it), with the primitives of [`shape_primitives`].
pub fn robot_entities(robot: &rotcal_core::Robot, t: f64) -> Vec<Value> {
    let colour = colour(0.9, 0.55, 0.1, 0.8);
    let mut out = Vec::new();
    for frame in robot.frames() {
        let primitives: Vec<_> = frame
            .geometry
            .collision
            .iter()
            .flat_map(|g| shape_primitives(&g.shape, &g.origin, &colour))
            .collect();
        if primitives.is_empty() {
            continue;
        }
        out.push(entity(
            t,
            &frame.name,
            &format!("{}/{}", robot.name(), frame.name),
            by_kind(primitives),
        ));
    }
    out
}
