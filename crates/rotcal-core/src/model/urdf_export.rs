//! Writing a model out as URDF text.

use std::fmt::Write;

use nalgebra::{Isometry3, IsometryMatrix3, Vector3};

use super::{Geometry, JointKind, Robot, Shape};
use crate::math::to_matrix_isometry;

impl Robot {
    /// The model as a URDF document. Kinematics, limits, inertials and geometry are kept;
    /// links fixed to a moving body are attached directly to that body's link. A non-identity
    /// base adds a `world` root link, a non-identity tool adds a `tcp` link below the tip.
    /// Mimic joints keep their `<mimic>` as declared, so the text loads back to the same
    /// coordinates.
    pub fn to_urdf_string(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "<?xml version=\"1.0\"?>");
        let _ = writeln!(
            s,
            "<!-- Written by rotcal from the model '{}'. -->",
            self.name().replace("--", "- -")
        );
        let _ = writeln!(s, "<robot name=\"{}\">", xml(self.name()));
        let frames = self.frames();
        let joints = self.joints();
        // The link frame that each joint moves (its child link).
        let anchor = |joint: Option<usize>| -> usize {
            match joint {
                None => 0,
                Some(j) => joints[j].link,
            }
        };
        for f in frames {
            let _ = writeln!(s, "  <link name=\"{}\">", xml(&f.name));
            if let Some(i) = &f.inertia {
                let m = &i.inertia_com;
                let _ = writeln!(s, "    <inertial>");
                let _ = writeln!(s, "      <origin xyz=\"{}\" rpy=\"0 0 0\"/>", vec3(&i.com));
                let _ = writeln!(s, "      <mass value=\"{}\"/>", i.mass);
                let _ = writeln!(
                    s,
                    "      <inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/>",
                    m[(0, 0)],
                    m[(0, 1)],
                    m[(0, 2)],
                    m[(1, 1)],
                    m[(1, 2)],
                    m[(2, 2)]
                );
                let _ = writeln!(s, "    </inertial>");
            }
            for g in &f.geometry.visual {
                write_geometry(&mut s, "visual", g);
            }
            for g in &f.geometry.collision {
                write_geometry(&mut s, "collision", g);
            }
            let _ = writeln!(s, "  </link>");
        }
        for (fi, f) in frames.iter().enumerate().skip(1) {
            let moving = joints.iter().position(|j| j.link == fi);
            match moving {
                Some(ji) => {
                    let j = &joints[ji];
                    let parent_link = anchor(j.parent);
                    let origin =
                        frames[parent_link].placement.inverse() * j.placement * f.placement;
                    let axis = f.placement.rotation.inverse() * Vector3::z();
                    let kind = match (j.kind, j.continuous) {
                        (JointKind::Revolute, true) => "continuous",
                        (JointKind::Revolute, false) => "revolute",
                        (JointKind::Prismatic, _) => "prismatic",
                    };
                    let _ = writeln!(s, "  <joint name=\"{}\" type=\"{kind}\">", xml(&j.name));
                    let _ = writeln!(s, "    {}", origin_tag(&origin));
                    let _ = writeln!(
                        s,
                        "    <parent link=\"{}\"/>",
                        xml(&frames[parent_link].name)
                    );
                    let _ = writeln!(s, "    <child link=\"{}\"/>", xml(&f.name));
                    let _ = writeln!(s, "    <axis xyz=\"{}\"/>", vec3(&axis));
                    let finite_or_zero = |v: f64| if v.is_finite() { v } else { 0.0 };
                    let l = &j.limits;
                    let bounds = if l.is_bounded() {
                        format!("lower=\"{}\" upper=\"{}\" ", l.lower, l.upper)
                    } else {
                        String::new()
                    };
                    let _ = writeln!(
                        s,
                        "    <limit {bounds}effort=\"{}\" velocity=\"{}\"/>",
                        finite_or_zero(l.effort),
                        finite_or_zero(l.velocity)
                    );
                    if let Some(m) = self.mimics().iter().find(|m| m.joint == j.name) {
                        let _ = writeln!(
                            s,
                            "    <mimic joint=\"{}\" multiplier=\"{}\" offset=\"{}\"/>",
                            xml(&m.leader),
                            m.multiplier,
                            m.offset
                        );
                    }
                    if j.damping != 0.0 || j.friction != 0.0 {
                        let _ = writeln!(
                            s,
                            "    <dynamics damping=\"{}\" friction=\"{}\"/>",
                            j.damping, j.friction
                        );
                    }
                    let _ = writeln!(s, "  </joint>");
                }
                None => {
                    let parent_link = anchor(f.parent_joint);
                    let origin = frames[parent_link].placement.inverse() * f.placement;
                    write_fixed(
                        &mut s,
                        &format!("{}_fixed", f.name),
                        &frames[parent_link].name,
                        &f.name,
                        &origin,
                    );
                }
            }
        }
        if *self.tool() != Isometry3::identity() {
            let _ = writeln!(s, "  <link name=\"tcp\"/>");
            write_fixed(
                &mut s,
                "tcp_fixed",
                &frames[self.tip()].name,
                "tcp",
                &to_matrix_isometry(self.tool()),
            );
        }
        if *self.base() != Isometry3::identity() {
            let _ = writeln!(s, "  <link name=\"world\"/>");
            write_fixed(
                &mut s,
                "world_fixed",
                "world",
                &frames[0].name,
                &to_matrix_isometry(self.base()),
            );
        }
        let _ = writeln!(s, "</robot>");
        s
    }
}

fn write_fixed(
    s: &mut String,
    name: &str,
    parent: &str,
    child: &str,
    origin: &IsometryMatrix3<f64>,
) {
    let _ = writeln!(s, "  <joint name=\"{}\" type=\"fixed\">", xml(name));
    let _ = writeln!(s, "    {}", origin_tag(origin));
    let _ = writeln!(s, "    <parent link=\"{}\"/>", xml(parent));
    let _ = writeln!(s, "    <child link=\"{}\"/>", xml(child));
    let _ = writeln!(s, "  </joint>");
}

fn vec3(v: &Vector3<f64>) -> String {
    let clean = |x: f64| if x.abs() < 1e-15 { 0.0 } else { x };
    format!("{} {} {}", clean(v.x), clean(v.y), clean(v.z))
}

fn origin_tag(m: &IsometryMatrix3<f64>) -> String {
    let (r, p, y) = m.rotation.euler_angles();
    format!(
        "<origin xyz=\"{}\" rpy=\"{}\"/>",
        vec3(&m.translation.vector),
        vec3(&Vector3::new(r, p, y))
    )
}

/// Writes one `<collision>` / `<visual>` element. Hexagonal prisms and convex hulls have no URDF
/// form: they are left out, with an XML comment saying so.
fn write_geometry(s: &mut String, tag: &str, g: &Geometry) {
    if matches!(
        g.shape,
        Shape::HexagonalPrism { .. } | Shape::ConvexHull { .. }
    ) {
        let _ = writeln!(
            s,
            "    <!-- a {tag} shape without a URDF form (hexagonal prism or convex hull) is left out -->"
        );
        return;
    }
    let name = g
        .name
        .as_ref()
        .map(|n| format!(" name=\"{}\"", xml(n)))
        .unwrap_or_default();
    let _ = writeln!(s, "    <{tag}{name}>");
    let _ = writeln!(s, "      {}", origin_tag(&to_matrix_isometry(&g.origin)));
    let shape = match &g.shape {
        Shape::Box { size } => format!("<box size=\"{}\"/>", vec3(size)),
        Shape::Cylinder { radius, length } => {
            format!("<cylinder radius=\"{radius}\" length=\"{length}\"/>")
        }
        Shape::Capsule { radius, length } => {
            format!("<capsule radius=\"{radius}\" length=\"{length}\"/>")
        }
        Shape::Sphere { radius } => format!("<sphere radius=\"{radius}\"/>"),
        Shape::Mesh {
            filename, scale, ..
        } => format!(
            "<mesh filename=\"{}\" scale=\"{}\"/>",
            xml(filename),
            vec3(scale)
        ),
        Shape::HexagonalPrism { .. } | Shape::ConvexHull { .. } => return,
    };
    let _ = writeln!(s, "      <geometry>{shape}</geometry>");
    let _ = writeln!(s, "    </{tag}>");
}

/// `text` escaped for an XML attribute value (`&`, `<`, `>`, `"` and `'`).
fn xml(text: &str) -> std::borrow::Cow<'_, str> {
    if !text.contains(['&', '<', '>', '"', '\'']) {
        return std::borrow::Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    std::borrow::Cow::Owned(out)
}
