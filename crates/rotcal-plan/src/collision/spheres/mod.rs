//! The fast path for sphere robot models (e.g. MotionBenchMaker's `*_spherized.urdf`) in scenes
//! of primitives: exact closed-form sphere tests without parry in the inner loop.
//!
//! Layout: the robot's spheres are stored structure-of-arrays (`x`, `y`, `z`, `r` slices),
//! grouped by rigid body (the joint that moves them; fixed joints are folded into the frame
//! placements, so the UR5's gripper links ride on `wrist_3`) and within it by link, so placing
//! them is one pose conversion per moving joint plus a vectorised loop, and the test of one
//! obstacle against all spheres of a link is a branch-free loop the compiler vectorises.
//! FK comes from rotcal-core ([`rotcal_core::Robot::forward_kinematics_joints`] into the caller's
//! [`KinematicsData`]). Early exits, cheapest first:
//! 1. per rigid body, a bounding sphere of its spheres against every obstacle's world box (one
//!    vectorised loop over the obstacles' SoA box centres and half extents), which keeps a short
//!    candidate list;
//! 2. per link, its bounding sphere against each candidate's box, then against the obstacle
//!    exactly;
//! 3. every sphere of the link against that obstacle (SoA loop);
//! 4. self-collision pairs (the model's checked body pairs) grouped by rigid-body pair and link
//!    pair, behind bounding-sphere tests of the two bodies, the two links, and each sphere
//!    against the other link.
//!
//! Bodies fixed to the world (UR5's base) are placed and tested against the scene once, when the
//! checker is built.
//!
//! Primitives: boxes, spheres and capsules are "rounded boxes" (a box of half extents `h`
//! Minkowski-summed with a ball of radius `rounding`: a sphere is `h = 0`, a capsule
//! `h = (0, 0, half length)`), whose distance to a point is exact in closed form; cylinders get
//! their own exact test (radial and axial excess in the cylinder frame). A ball touches a shape
//! when the distance from its centre is `<=` its radius (contact counts), as on the parry path.

use nalgebra::{Matrix3, Point3, Vector3};
use rotcal_core::{KinematicsData, Robot};

mod lanes;
mod primitive;

pub(crate) use lanes::{PlacedLanes, LANES};
use primitive::{pos, Primitive};

use super::robot_model::RobotCollisionModel;
use super::sweep::{Group, Levers, SweepData};
use super::world::Obstacle;

/// The spheres of one link (frame).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Link {
    /// Rigid body (index into `SphereChecker::bodies`).
    body: usize,
    /// Range into the sphere arrays.
    start: usize,
    end: usize,
    /// Bounding sphere of the link's spheres (centre in the body frame, radius).
    centre: [f64; 3],
    radius: f64,
}

/// Spheres moved by one joint (`None`: fixed to the world), a contiguous range of links.
#[derive(Debug, Clone, Copy, PartialEq)]
struct RigidBody {
    joint: Option<usize>,
    links: (usize, usize),
    spheres: (usize, usize),
    /// Bounding sphere of the body's spheres (centre in the body frame, radius).
    centre: [f64; 3],
    radius: f64,
}

/// Self-collision sphere pairs between two links, as a dense block: sphere `i` of link `a`
/// against sphere `j` of link `b` touches when their squared distance is `<= reach2[i * nb + j]`
/// (`-1` for pairs that are not checked), so the loop over `b`'s spheres is branch-free.
#[derive(Debug, Clone, Copy, PartialEq)]
struct PairGroup {
    a: usize,
    b: usize,
    /// Offset of the block in `SphereChecker::reach2`.
    offset: usize,
}

/// The link pairs checked between two rigid bodies, behind one bounding-sphere test.
#[derive(Debug, Clone, Copy, PartialEq)]
struct BodyPair {
    a: usize,
    b: usize,
    /// Range into `SphereChecker::groups`.
    groups: (usize, usize),
}

/// Scratch of one query: world sphere centres, link centres, obstacle candidates. Made by
/// [`SphereChecker::scratch`] (with the bodies fixed to the world already placed); one per
/// thread.
#[derive(Debug, Clone, Default)]
pub(crate) struct Placed {
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    link_centres: Vec<[f64; 3]>,
    body_centres: Vec<[f64; 3]>,
    /// Per obstacle, squared distance from the current body's bounding-sphere centre to the
    /// obstacle's box minus the squared radius (`<= 0`: they overlap).
    excess: Vec<f64>,
    /// Obstacles whose box the current body's bounding sphere touches.
    candidates: Vec<usize>,
    /// Per link, the largest growth of its spheres in a swept check (m).
    grow: Vec<f64>,
    /// Per rigid body, the largest growth of its links.
    body_grow: Vec<f64>,
    /// Per sphere, how much it is grown in a swept check (its centre's own bound).
    sphere_grow: Vec<f64>,
    /// The growth scratch of the motion being certified (per link: [`Levers`] has one group
    /// per link).
    sweep: SweepData,
}

/// Sphere model + primitive scene (see the module docs). Built by [`SphereChecker::new`] only
/// when every robot body is a ball and every obstacle a box, sphere, capsule or cylinder.
#[derive(Clone)]
pub(crate) struct SphereChecker {
    bodies: Vec<RigidBody>,
    links: Vec<Link>,
    /// Sphere centres in their rigid body's frame (world for fixed ones) and radii including
    /// padding, grouped by body and link.
    lx: Vec<f64>,
    ly: Vec<f64>,
    lz: Vec<f64>,
    r: Vec<f64>,
    primitives: Vec<Primitive>,
    /// Obstacle world boxes, SoA (centre, half extents).
    ox: Vec<f64>,
    oy: Vec<f64>,
    oz: Vec<f64>,
    hx: Vec<f64>,
    hy: Vec<f64>,
    hz: Vec<f64>,
    body_pairs: Vec<BodyPair>,
    groups: Vec<PairGroup>,
    /// Squared contact distances of the self-collision blocks (see [`PairGroup`]).
    reach2: Vec<f64>,
    /// Sphere pairs checked for self-collision.
    pairs: usize,
    /// Whether a body fixed to the world touches the scene (then no state is free).
    fixed_collides: bool,
    /// The scratch with the bodies fixed to the world placed: the start of every
    /// [`SphereChecker::scratch`].
    fixed_placed: Placed,
    /// Lever arms of the rigid bodies (sphere centres), for swept checks; `None` when a
    /// prismatic joint of unbounded travel carries other joints.
    levers: Option<Levers>,
}

impl std::fmt::Debug for SphereChecker {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SphereChecker")
            .field("spheres", &self.r.len())
            .field("links", &self.links.len())
            .field("rigid_bodies", &self.bodies.len())
            .field("obstacles", &self.primitives.len())
            .field("self_body_pairs", &self.body_pairs.len())
            .field("self_link_pairs", &self.groups.len())
            .field("self_sphere_pairs", &self.pairs)
            .finish()
    }
}

/// Squared distance between two points.
#[inline(always)]
fn dist2(a: [f64; 3], b: [f64; 3]) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)
}

impl SphereChecker {
    /// The fast checker for `model` (built for `robot`) among `obstacles`, or `None` when some
    /// body is not a ball or some obstacle is not a primitive (then the parry path is the only
    /// one).
    pub(crate) fn new(
        robot: &Robot,
        model: &RobotCollisionModel,
        obstacles: &[Obstacle],
    ) -> Option<Self> {
        let primitives = obstacles
            .iter()
            .map(Primitive::new)
            .collect::<Option<Vec<_>>>()?;
        if model.bodies.iter().any(|b| b.ball.is_none()) {
            return None;
        }
        let frames = robot.frames();
        let joint_of = |f: usize| frames.get(f).map(|fr| fr.parent_joint);
        // Order spheres by (rigid body, frame); stable, so a link keeps its spheres' order.
        let mut order: Vec<usize> = (0..model.bodies.len()).collect();
        let key = |i: usize| {
            let f = model.bodies[i].frame;
            (joint_of(f).flatten().map_or(0, |j| j + 1), f)
        };
        order.sort_by_key(|&i| key(i));
        let mut slot = vec![0; model.bodies.len()];
        let (mut lx, mut ly, mut lz, mut r) = (vec![], vec![], vec![], vec![]);
        let mut links: Vec<Link> = Vec::new();
        let mut bodies: Vec<RigidBody> = Vec::new();
        let mut link_frames: Vec<usize> = Vec::new();
        for (k, &i) in order.iter().enumerate() {
            let b = &model.bodies[i];
            let frame = frames.get(b.frame)?;
            slot[i] = k;
            let t = b.local.translation;
            let local = Point3::new(t.x, t.y, t.z);
            // Centre in the joint frame (or the world for spheres on fixed frames).
            let c = match frame.parent_joint {
                Some(_) => frame.placement * local,
                None => robot.base() * (frame.placement * local),
            };
            lx.push(c.x);
            ly.push(c.y);
            lz.push(c.z);
            r.push(b.ball.unwrap_or(0.0) + b.padding);
            match bodies.last_mut() {
                Some(body) if body.joint == frame.parent_joint => body.spheres.1 = k + 1,
                _ => bodies.push(RigidBody {
                    joint: frame.parent_joint,
                    links: (links.len(), links.len()),
                    spheres: (k, k + 1),
                    centre: [0.0; 3],
                    radius: 0.0,
                }),
            }
            let body = bodies.len() - 1;
            match (links.last_mut(), link_frames.last()) {
                (Some(l), Some(&f)) if f == b.frame => l.end = k + 1,
                _ => {
                    links.push(Link {
                        body,
                        start: k,
                        end: k + 1,
                        centre: [0.0; 3],
                        radius: 0.0,
                    });
                    link_frames.push(b.frame);
                    bodies[body].links.1 = links.len();
                }
            }
        }
        // Bounding spheres: centroid of the centres, radius to the farthest sphere surface.
        let bound = |s: usize, e: usize| {
            let n = (e - s) as f64;
            let c = (s..e)
                .fold([0.0; 3], |c, i| [c[0] + lx[i], c[1] + ly[i], c[2] + lz[i]])
                .map(|v| v / n);
            let radius = (s..e)
                .map(|i| dist2([lx[i], ly[i], lz[i]], c).sqrt() + r[i])
                .fold(0.0, f64::max);
            (c, radius)
        };
        for l in &mut links {
            (l.centre, l.radius) = bound(l.start, l.end);
        }
        for b in &mut bodies {
            (b.centre, b.radius) = bound(b.spheres.0, b.spheres.1);
        }
        let link_of = |s: usize| links.iter().position(|l| (l.start..l.end).contains(&s));
        // Sphere pairs keyed by (body a, body b, link a, link b), a <= b.
        let mut pairs: Vec<(usize, usize, usize, usize, usize, usize)> = Vec::new();
        for &(i, j) in &model.self_pairs {
            let (si, sj) = (slot[i], slot[j]);
            let (li, lj) = (link_of(si)?, link_of(sj)?);
            let (li, lj, si, sj) = if li <= lj {
                (li, lj, si, sj)
            } else {
                (lj, li, sj, si)
            };
            pairs.push((links[li].body, links[lj].body, li, lj, si, sj));
        }
        pairs.sort_unstable();
        let (mut body_pairs, mut groups, mut reach2) =
            (Vec::<BodyPair>::new(), Vec::new(), Vec::new());
        for &(ba, bb, la, lb, si, sj) in &pairs {
            if groups
                .last()
                .is_none_or(|g: &PairGroup| (g.a, g.b) != (la, lb))
            {
                let (na, nb) = (
                    links[la].end - links[la].start,
                    links[lb].end - links[lb].start,
                );
                groups.push(PairGroup {
                    a: la,
                    b: lb,
                    offset: reach2.len(),
                });
                reach2.resize(reach2.len() + na * nb, -1.0);
                match body_pairs.last_mut() {
                    Some(p) if (p.a, p.b) == (ba, bb) => p.groups.1 = groups.len(),
                    _ => body_pairs.push(BodyPair {
                        a: ba,
                        b: bb,
                        groups: (groups.len() - 1, groups.len()),
                    }),
                }
            }
            let g = groups[groups.len() - 1];
            let nb = links[lb].end - links[lb].start;
            let rr = r[si] + r[sj];
            reach2[g.offset + (si - links[la].start) * nb + (sj - links[lb].start)] = rr * rr;
        }
        let n = lx.len();
        let mut checker = Self {
            fixed_placed: Placed {
                x: vec![0.0; n],
                y: vec![0.0; n],
                z: vec![0.0; n],
                link_centres: vec![[0.0; 3]; links.len()],
                excess: vec![0.0; primitives.len()],
                candidates: Vec::with_capacity(primitives.len()),
                body_centres: vec![[0.0; 3]; bodies.len()],
                grow: vec![0.0; links.len()],
                body_grow: vec![0.0; bodies.len()],
                sphere_grow: vec![0.0; n],
                sweep: SweepData::default(),
            },
            // One lever group per link: a link's spheres grow by its own displacement bound.
            levers: Levers::new(
                robot,
                links
                    .iter()
                    .map(|l| Group {
                        joint: bodies[l.body].joint,
                        centre: Vector3::from(l.centre),
                        spread: (l.start..l.end)
                            .map(|i| dist2([lx[i], ly[i], lz[i]], l.centre).sqrt())
                            .fold(0.0, f64::max),
                    })
                    .collect(),
            ),
            bodies,
            links,
            lx,
            ly,
            lz,
            r,
            ox: primitives.iter().map(|p| p.centre[0]).collect(),
            oy: primitives.iter().map(|p| p.centre[1]).collect(),
            oz: primitives.iter().map(|p| p.centre[2]).collect(),
            hx: primitives.iter().map(|p| p.aabb[0]).collect(),
            hy: primitives.iter().map(|p| p.aabb[1]).collect(),
            hz: primitives.iter().map(|p| p.aabb[2]).collect(),
            primitives,
            body_pairs,
            groups,
            reach2,
            pairs: pairs.len(),
            fixed_collides: false,
        };
        if let Some(levers) = &checker.levers {
            checker.fixed_placed.sweep = levers.sweep_data();
        }
        // Bodies fixed to the world: placed (identity, their centres are world coordinates)
        // and tested once; their scratch slots are never overwritten.
        let mut placed = std::mem::take(&mut checker.fixed_placed);
        for bi in 0..checker.bodies.len() {
            if checker.bodies[bi].joint.is_none() {
                let free = checker.place_body(
                    bi,
                    &Matrix3::identity(),
                    &Vector3::zeros(),
                    None,
                    &mut placed,
                );
                checker.fixed_collides |= !free;
            }
        }
        checker.fixed_placed = placed;
        Some(checker)
    }

    /// A scratch for [`SphereChecker::is_free`] (one per thread).
    pub(crate) fn scratch(&self) -> Placed {
        self.fixed_placed.clone()
    }

    /// The lever arms of the rigid bodies, if swept checks are possible.
    pub(crate) fn levers(&self) -> Option<&Levers> {
        self.levers.as_ref()
    }

    /// Place the spheres of rigid body `bi` with rotation `m` and translation `t` into `placed`
    /// and test them against the scene; `false` on contact. With `sweep = Some(h)`, each
    /// sphere is grown by its displacement bound over the piece of half-length `h` of the
    /// motion prepared in `placed` (see [`SphereChecker::is_free_grown`]).
    fn place_body(
        &self,
        bi: usize,
        m: &Matrix3<f64>,
        t: &Vector3<f64>,
        sweep: Option<f64>,
        placed: &mut Placed,
    ) -> bool {
        let grown = sweep.is_some();
        let body = &self.bodies[bi];
        let (s, e) = body.spheres;
        let Placed {
            x,
            y,
            z,
            link_centres,
            body_centres,
            excess,
            candidates,
            grow,
            body_grow,
            sphere_grow,
            sweep: sweep_data,
            ..
        } = placed;
        // The expression of the sphere loop below (and of the lane checker).
        let place = |c: [f64; 3]| {
            [
                m[(0, 0)] * c[0] + m[(0, 1)] * c[1] + m[(0, 2)] * c[2] + t.x,
                m[(1, 0)] * c[0] + m[(1, 1)] * c[1] + m[(1, 2)] * c[2] + t.y,
                m[(2, 0)] * c[0] + m[(2, 1)] * c[1] + m[(2, 2)] * c[2] + t.z,
            ]
        };
        let (wx, wy, wz) = (&mut x[s..e], &mut y[s..e], &mut z[s..e]);
        let (px, py, pz) = (&self.lx[s..e], &self.ly[s..e], &self.lz[s..e]);
        for i in 0..e - s {
            wx[i] = m[(0, 0)] * px[i] + m[(0, 1)] * py[i] + m[(0, 2)] * pz[i] + t.x;
            wy[i] = m[(1, 0)] * px[i] + m[(1, 1)] * py[i] + m[(1, 2)] * pz[i] + t.y;
            wz[i] = m[(2, 0)] * px[i] + m[(2, 1)] * py[i] + m[(2, 2)] * pz[i] + t.z;
        }
        if let (Some(h), Some(levers)) = (sweep, &self.levers) {
            // Each sphere's own bound; a link's and the body's are their spheres' largest.
            let mut body_max: f64 = 0.0;
            for li in body.links.0..body.links.1 {
                let (a, b) = (self.links[li].start, self.links[li].end);
                let points = [&x[a..b], &y[a..b], &z[a..b]];
                let link_max =
                    levers.points_growth(li, points, sweep_data, h, &mut sphere_grow[a..b]);
                grow[li] = link_max;
                body_max = body_max.max(link_max);
            }
            body_grow[bi] = body_max;
        }
        // Broad phase of the whole body against every obstacle box (one vectorised loop).
        let cb = place(body.centre);
        body_centres[bi] = cb;
        let n = excess.len();
        // Plain slices (not `&mut Vec`), so the stores below cannot alias the buffers'
        // headers and the loop vectorises.
        let excess = &mut excess[..n];
        let (ox, oy, oz) = (&self.ox[..n], &self.oy[..n], &self.oz[..n]);
        let (hx, hy, hz) = (&self.hx[..n], &self.hy[..n], &self.hz[..n]);
        let reach = body.radius + if grown { body_grow[bi] } else { 0.0 };
        let r2 = reach * reach;
        for k in 0..n {
            let ex = pos((cb[0] - ox[k]).abs() - hx[k]);
            let ey = pos((cb[1] - oy[k]).abs() - hy[k]);
            let ez = pos((cb[2] - oz[k]).abs() - hz[k]);
            excess[k] = ex * ex + ey * ey + ez * ez - r2;
        }
        candidates.clear();
        candidates.extend((0..n).filter(|&k| excess[k] <= 0.0));
        let single = body.links.1 - body.links.0 == 1;
        for li in body.links.0..body.links.1 {
            let l = &self.links[li];
            let c = if single { cb } else { place(l.centre) };
            link_centres[li] = c;
            let grow = if grown { grow[li] } else { 0.0 };
            let sphere_grow = &sphere_grow[l.start..l.end];
            for &k in candidates.iter() {
                let p = &self.primitives[k];
                if !single && !p.box_touches(c, l.radius + grow) {
                    continue;
                }
                if p.touches(c, l.radius + grow)
                    && p.touches_any(
                        &x[l.start..l.end],
                        &y[l.start..l.end],
                        &z[l.start..l.end],
                        &self.r[l.start..l.end],
                        |i| if grown { sphere_grow[i] } else { 0.0 },
                    )
                {
                    return false;
                }
            }
        }
        true
    }

    /// Whether the robot, placed by the last [`Robot::forward_kinematics_joints`] call into `data`, is
    /// free of collisions with the scene and itself.
    pub(crate) fn is_free(&self, data: &KinematicsData, placed: &mut Placed) -> bool {
        self.free(data, placed, None)
    }

    /// Prepares `placed` for swept checks ([`SphereChecker::is_free_grown`]) along the straight
    /// motion of signed joint steps `delta`; `false` without [`SphereChecker::levers`].
    pub(crate) fn start_sweep(&self, placed: &mut Placed, delta: &[f64]) -> bool {
        let Some(levers) = &self.levers else {
            return false;
        };
        levers.start_sweep(delta, &mut placed.sweep);
        true
    }

    /// [`SphereChecker::is_free`] with every sphere grown by its displacement bound over the
    /// piece of half-length `scale` (a fraction of the motion of signed joint steps `delta`
    /// that [`SphereChecker::start_sweep`] prepared) around the placed state: its sweep over
    /// that piece. Each sphere takes its centre's own bound ([`Levers::points_growth`]), the
    /// bounding-sphere culls of a link or body the largest of its spheres'. Needs
    /// [`SphereChecker::levers`].
    pub(crate) fn is_free_grown(
        &self,
        data: &KinematicsData,
        placed: &mut Placed,
        delta: &[f64],
        scale: f64,
    ) -> bool {
        let Some(levers) = &self.levers else {
            return false;
        };
        levers.place_sweep(data, delta, &mut placed.sweep);
        self.free(data, placed, (scale > 0.0).then_some(scale))
    }

    fn free(&self, data: &KinematicsData, placed: &mut Placed, sweep: Option<f64>) -> bool {
        let grown = sweep.is_some();
        if self.fixed_collides {
            return false;
        }
        for (bi, body) in self.bodies.iter().enumerate() {
            // Bodies fixed to the world were placed and tested once, in `new`.
            let Some(j) = body.joint else { continue };
            let pose = data.joint_transform(j);
            if !self.place_body(
                bi,
                pose.rotation.matrix(),
                &pose.translation.vector,
                sweep,
                placed,
            ) {
                return false;
            }
        }
        let Placed {
            x,
            y,
            z,
            link_centres,
            body_centres,
            grow,
            body_grow,
            sphere_grow,
            ..
        } = placed;
        for bp in &self.body_pairs {
            let g = if grown {
                body_grow[bp.a] + body_grow[bp.b]
            } else {
                0.0
            };
            let reach = self.bodies[bp.a].radius + self.bodies[bp.b].radius + g;
            if dist2(body_centres[bp.a], body_centres[bp.b]) > reach * reach {
                continue;
            }
            for group in &self.groups[bp.groups.0..bp.groups.1] {
                let (la, lb) = (&self.links[group.a], &self.links[group.b]);
                let g = if grown {
                    grow[group.a] + grow[group.b]
                } else {
                    0.0
                };
                let reach = la.radius + lb.radius + g;
                if dist2(link_centres[group.a], link_centres[group.b]) > reach * reach {
                    continue;
                }
                let nb = lb.end - lb.start;
                let (bx, by, bz) = (
                    &x[lb.start..lb.end],
                    &y[lb.start..lb.end],
                    &z[lb.start..lb.end],
                );
                // A count, not a `bool` OR: integer sums vectorise.
                let mut hits = 0u32;
                let cb = link_centres[group.b];
                for (i, row) in (la.start..la.end).zip(self.reach2[group.offset..].chunks_exact(nb))
                {
                    let (ax, ay, az) = (x[i], y[i], z[i]);
                    // Row cull: sphere i against link b's bounding sphere.
                    let reach = self.r[i] + lb.radius + g;
                    if dist2([ax, ay, az], cb) > reach * reach {
                        continue;
                    }
                    let n = nb.min(row.len());
                    let (bx, by, bz, row) = (&bx[..n], &by[..n], &bz[..n], &row[..n]);
                    if g == 0.0 {
                        for j in 0..n {
                            let (dx, dy, dz) = (ax - bx[j], ay - by[j], az - bz[j]);
                            hits += u32::from(dx * dx + dy * dy + dz * dz <= row[j]);
                        }
                    } else {
                        // Grown: the contact distance of each checked pair plus the two
                        // spheres' growth.
                        let (ga, gb) = (sphere_grow[i], &sphere_grow[lb.start..lb.end]);
                        let gb = &gb[..n];
                        for j in 0..n {
                            let (dx, dy, dz) = (ax - bx[j], ay - by[j], az - bz[j]);
                            let reach = row[j].max(0.0).sqrt() + ga + gb[j];
                            hits += u32::from(
                                row[j] >= 0.0 && dx * dx + dy * dy + dz * dz <= reach * reach,
                            );
                        }
                    }
                }
                if hits > 0 {
                    return false;
                }
            }
        }
        true
    }
}
