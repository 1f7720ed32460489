//! [`LANES`] configurations checked at once (VAMP's layout): every sphere's world position is
//! stored for all lanes side by side, so each test of the scalar checker runs on a short vector
//! of configurations (the compiler's SIMD lanes) and the culls (body and link bounding spheres,
//! obstacle boxes, self-collision rows) are paid once per group of configurations. A cull skips
//! only when it holds in every lane, and a contact in any lane is a contact, so the answer is
//! "every configuration is free", exactly as [`SphereChecker::is_free`] on each of them (same
//! expressions, same rounding).

use rotcal_core::{KinematicsLanes, Quad};

use super::primitive::pos;
use super::SphereChecker;

/// Configurations per group: the states the sampled motion check hands over at once.
pub(crate) const LANES: usize = crate::space::MOTION_GROUP;
// The poses come from the core's four-wide forward kinematics.
const _: () = assert!(LANES == rotcal_core::QUAD);

/// One value per lane.
type Lanes = [f64; LANES];

/// Scratch of a lane query: sphere positions (sphere `s`, lane `l` at `s * LANES + l`), the
/// spheres' radii repeated per lane, link and body centres per lane, obstacle candidates. Made
/// by [`SphereChecker::lanes_scratch`]; one per thread.
#[derive(Debug, Clone, Default)]
pub(crate) struct PlacedLanes {
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    r: Vec<f64>,
    link_centres: Vec<[Lanes; 3]>,
    body_centres: Vec<[Lanes; 3]>,
    candidates: Vec<usize>,
}

/// Squared distance between two points in lane `l`, computed as the scalar checker's `dist2`.
#[inline(always)]
fn dist2_lane(a: &[Lanes; 3], b: &[Lanes; 3], l: usize) -> f64 {
    (a[0][l] - b[0][l]).powi(2) + (a[1][l] - b[1][l]).powi(2) + (a[2][l] - b[2][l]).powi(2)
}

/// Whether the two points are farther apart than `reach` in every lane (branch-free over the
/// lanes, so it vectorises).
#[inline(always)]
fn apart(a: &[Lanes; 3], b: &[Lanes; 3], reach: f64) -> bool {
    let mut far = true;
    for l in 0..LANES {
        far &= dist2_lane(a, b, l) > reach * reach;
    }
    far
}

/// The lane groups of spheres `start..end` in a lane-major coordinate array.
#[inline(always)]
fn lane_groups(v: &[f64], start: usize, end: usize) -> &[Lanes] {
    v[start * LANES..end * LANES].as_chunks::<LANES>().0
}

impl SphereChecker {
    /// A scratch for [`SphereChecker::all_free_lanes`] (one per thread), with the bodies fixed
    /// to the world placed in every lane.
    pub(crate) fn lanes_scratch(&self) -> PlacedLanes {
        let n = self.r.len();
        let spread = |v: &[f64]| v.iter().flat_map(|&v| [v; LANES]).collect::<Vec<f64>>();
        let lanes = |c: &[f64; 3]| c.map(|v| [v; LANES]);
        let fixed = &self.fixed_placed;
        PlacedLanes {
            x: spread(&fixed.x[..n]),
            y: spread(&fixed.y[..n]),
            z: spread(&fixed.z[..n]),
            r: spread(&self.r),
            link_centres: fixed.link_centres.iter().map(lanes).collect(),
            body_centres: fixed.body_centres.iter().map(lanes).collect(),
            candidates: Vec::with_capacity(self.primitives.len()),
        }
    }

    /// Whether the robot is free of collisions with the scene and itself in every one of the
    /// [`LANES`] configurations placed (by [`rotcal_core::Robot::forward_kinematics_joints`])
    /// in `data`.
    pub(crate) fn all_free_lanes(&self, data: &KinematicsLanes, placed: &mut PlacedLanes) -> bool {
        // Compiled for AVX2 where the CPU has it: the lane loops run four wide.
        rotcal_core::run_wide(
            placed,
            #[inline(always)]
            |placed| self.all_free_lanes_inlined(data, placed),
        )
    }

    #[inline(always)]
    fn all_free_lanes_inlined(&self, data: &KinematicsLanes, placed: &mut PlacedLanes) -> bool {
        if self.fixed_collides {
            return false;
        }
        for (bi, body) in self.bodies.iter().enumerate() {
            let Some(j) = body.joint else { continue };
            if !self.place_body_lanes(bi, data, j, placed) {
                return false;
            }
        }
        self.self_free_lanes(placed)
    }

    /// [`SphereChecker::place_body`] (without growth) for every lane: places rigid body `bi`
    /// at `poses` and tests it against the scene; `false` on contact in any lane.
    #[inline(always)]
    fn place_body_lanes(
        &self,
        bi: usize,
        data: &KinematicsLanes,
        joint: usize,
        placed: &mut PlacedLanes,
    ) -> bool {
        let body = &self.bodies[bi];
        let (s, e) = body.spheres;
        let PlacedLanes {
            x,
            y,
            z,
            r,
            link_centres,
            body_centres,
            candidates,
        } = placed;
        // The poses' entries, already one lane per configuration (rotation by columns).
        let columns = data.rotation(joint);
        let m: [[Lanes; 3]; 3] =
            std::array::from_fn(|row| std::array::from_fn(|col| columns[col][row].0));
        let t: [Lanes; 3] = data.translation(joint).map(|v| v.0);
        // The expression of `SphereChecker::place_body`, lane by lane (the same bits).
        let place = |c: [f64; 3]| -> [Lanes; 3] {
            std::array::from_fn(|k| {
                std::array::from_fn(|l| {
                    m[k][0][l] * c[0] + m[k][1][l] * c[1] + m[k][2][l] * c[2] + t[k][l]
                })
            })
        };
        let cb = place(body.centre);
        body_centres[bi] = cb;
        // Broad phase: the obstacles whose box the body's bounding sphere touches in some lane.
        let r2 = body.radius * body.radius;
        candidates.clear();
        // Slices of the obstacle count: no index checks in the loop.
        let n = self.primitives.len();
        let (oxs, oys, ozs) = (&self.ox[..n], &self.oy[..n], &self.oz[..n]);
        let (hxs, hys, hzs) = (&self.hx[..n], &self.hy[..n], &self.hz[..n]);
        for k in 0..n {
            let (ox, oy, oz) = (oxs[k], oys[k], ozs[k]);
            let (hx, hy, hz) = (hxs[k], hys[k], hzs[k]);
            let mut touches = false;
            for l in 0..LANES {
                let ex = pos((cb[0][l] - ox).abs() - hx);
                let ey = pos((cb[1][l] - oy).abs() - hy);
                let ez = pos((cb[2][l] - oz).abs() - hz);
                touches |= ex * ex + ey * ey + ez * ez - r2 <= 0.0;
            }
            if touches {
                candidates.push(k);
            }
        }
        let (px, py, pz) = (&self.lx[s..e], &self.ly[s..e], &self.lz[s..e]);
        let (wx, wy, wz) = (
            &mut x[s * LANES..e * LANES],
            &mut y[s * LANES..e * LANES],
            &mut z[s * LANES..e * LANES],
        );
        // Lane groups as arrays (no index checks in the loop).
        let (wx, wy, wz) = (
            wx.as_chunks_mut::<LANES>().0,
            wy.as_chunks_mut::<LANES>().0,
            wz.as_chunks_mut::<LANES>().0,
        );
        // In `Quad` arithmetic, one vector operation per term: written lane by lane, the
        // compiler kept the 36 pose entries as scalars and placed every lane on its own.
        let (mq, tq) = (m.map(|row| row.map(Quad)), t.map(Quad));
        let local = px.iter().zip(py).zip(pz);
        for (((wx, wy), wz), ((&px, &py), &pz)) in wx.iter_mut().zip(wy).zip(wz).zip(local) {
            let (px, py, pz) = (Quad([px; LANES]), Quad([py; LANES]), Quad([pz; LANES]));
            *wx = (mq[0][0] * px + mq[0][1] * py + mq[0][2] * pz + tq[0]).0;
            *wy = (mq[1][0] * px + mq[1][1] * py + mq[1][2] * pz + tq[1]).0;
            *wz = (mq[2][0] * px + mq[2][1] * py + mq[2][2] * pz + tq[2]).0;
        }
        let single = body.links.1 - body.links.0 == 1;
        for li in body.links.0..body.links.1 {
            let link = &self.links[li];
            let c = if single { cb } else { place(link.centre) };
            link_centres[li] = c;
            let (a, b) = (link.start * LANES, link.end * LANES);
            for &k in candidates.iter() {
                let p = &self.primitives[k];
                if p.touches_in_lanes(&c, link.radius, single)
                    && p.touches_any(&x[a..b], &y[a..b], &z[a..b], &r[a..b], |_| 0.0)
                {
                    return false;
                }
            }
        }
        true
    }

    /// The self-collision pairs of [`SphereChecker::is_free`] (without growth) in every lane.
    #[inline(always)]
    fn self_free_lanes(&self, placed: &PlacedLanes) -> bool {
        let PlacedLanes {
            x,
            y,
            z,
            link_centres,
            body_centres,
            ..
        } = placed;
        for bp in &self.body_pairs {
            let reach = self.bodies[bp.a].radius + self.bodies[bp.b].radius;
            if apart(&body_centres[bp.a], &body_centres[bp.b], reach) {
                continue;
            }
            for group in &self.groups[bp.groups.0..bp.groups.1] {
                let (la, lb) = (&self.links[group.a], &self.links[group.b]);
                if apart(
                    &link_centres[group.a],
                    &link_centres[group.b],
                    la.radius + lb.radius,
                ) {
                    continue;
                }
                let nb = lb.end - lb.start;
                // Lane groups as arrays (no index checks in the loops).
                let (bx, by, bz) = (
                    lane_groups(x, lb.start, lb.end),
                    lane_groups(y, lb.start, lb.end),
                    lane_groups(z, lb.start, lb.end),
                );
                let (ax, ay, az) = (
                    lane_groups(x, la.start, la.end),
                    lane_groups(y, la.start, la.end),
                    lane_groups(z, la.start, la.end),
                );
                let cb = &link_centres[group.b];
                let mut hits = 0u32;
                let rows = self.reach2[group.offset..].chunks_exact(nb);
                for ((((&ax, &ay), &az), &r), row) in ax
                    .iter()
                    .zip(ay)
                    .zip(az)
                    .zip(&self.r[la.start..la.end])
                    .zip(rows)
                {
                    let a: [Lanes; 3] = [ax, ay, az];
                    // Row cull: sphere i against link b's bounding sphere, in every lane.
                    if apart(&a, cb, r + lb.radius) {
                        continue;
                    }
                    for (((bx, by), bz), &reach2) in bx.iter().zip(by).zip(bz).zip(row) {
                        for l in 0..LANES {
                            let (dx, dy, dz) = (a[0][l] - bx[l], a[1][l] - by[l], a[2][l] - bz[l]);
                            hits += u32::from(dx * dx + dy * dy + dz * dz <= reach2);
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
