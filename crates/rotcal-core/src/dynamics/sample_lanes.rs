//! RNEA and CRBA with one sample in each lane: every quantity of the recursions is a [`V4`]
//! holding that quantity for four samples, so one pass computes four samples with the
//! instructions a scalar pass needs for one (structure of arrays).
//!
//! The recursions are Featherstone's, in each joint's own frame: motions are carried from the
//! parent's frame to the child's and forces back, and the composite inertias of the CRBA are
//! moved to the parent's frame before they are summed. A single sample runs in all four lanes
//! at once (the cost of one pass) and the batch functions run four different samples, so that
//! a sample's result does not depend on the lane or on its neighbours: single-sample and batch
//! calls agree bit for bit.
//!
//! The TCP wrench of [`DynamicsOptions`] is not handled here; [`Robot::rnea`] uses the
//! world-frame kernel of `world.rs` when one is set.

use super::spatial::RigidInertia;
use super::DynamicsOptions;
use crate::math::sin_cos_with;
use crate::model::{Joint, JointKind, Robot};
use crate::simd::{Lanes, V4};

/// Four samples of a 3-vector.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct X3 {
    x: V4,
    y: V4,
    z: V4,
}

/// Four samples of a spatial vector (motion or force) in one joint frame: angular and linear
/// parts.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Sv {
    ang: X3,
    lin: X3,
}

/// Four samples of a rigid-body inertia about a joint frame's origin: mass, first moment and
/// the rotational inertia's upper triangle `xx yy zz xy xz yz`.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Body4 {
    m: V4,
    h: X3,
    i: [V4; 6],
}

/// A rotation matrix (rows) in every lane.
type Rot4 = [[V4; 3]; 3];

/// A joint's constants in every lane: its placement (`base · placement` for a joint on the
/// root link) and its body inertia.
#[derive(Debug, Clone)]
struct JointLanes {
    r: Rot4,
    t: X3,
    body: Body4,
}

impl JointLanes {
    fn new(j: &Joint, body: &RigidInertia) -> Self {
        let p = if j.parent.is_some() {
            &j.placement
        } else {
            &j.world_placement
        };
        let (m, t) = (p.rotation.matrix(), p.translation.vector);
        Self {
            r: std::array::from_fn(|a| std::array::from_fn(|b| V4([m[(a, b)]; 4]))),
            t: X3 {
                x: V4([t.x; 4]),
                y: V4([t.y; 4]),
                z: V4([t.z; 4]),
            },
            body: splat_body(crate::simd::Portable, body),
        }
    }

    /// The joint axis (the placement's z axis) in the parent's frame.
    #[inline(always)]
    fn axis(&self) -> X3 {
        X3 {
            x: self.r[0][2],
            y: self.r[1][2],
            z: self.r[2][2],
        }
    }
}

/// Per-joint buffers of the lane kernels.
#[derive(Debug, Clone)]
pub(crate) struct LaneWorkspace {
    /// The joints' constants.
    joints: Vec<JointLanes>,
    /// Joint positions, velocities and accelerations (or torques), one sample per lane.
    pub q: Vec<V4>,
    pub qd: Vec<V4>,
    pub qdd: Vec<V4>,
    /// `(sin q, cos q)` of revolute joints.
    sc: Vec<(V4, V4)>,
    /// Velocity, acceleration and force (subtree force after the backward pass).
    v: Vec<Sv>,
    a: Vec<Sv>,
    f: Vec<Sv>,
    /// CRBA: composite inertia of the subtree, in the joint's frame.
    ic: Vec<Body4>,
    /// Joint torques.
    pub tau: Vec<V4>,
    /// CRBA: the mass matrix, row-major.
    pub mass: Vec<V4>,
}

impl LaneWorkspace {
    /// Buffers for `robot`.
    pub(crate) fn new(robot: &Robot) -> Self {
        let n = robot.dof();
        Self {
            joints: robot
                .joints()
                .iter()
                .zip(&robot.dynamics.bodies)
                .map(|(j, b)| JointLanes::new(j, b))
                .collect(),
            q: vec![V4::ZERO; n],
            qd: vec![V4::ZERO; n],
            qdd: vec![V4::ZERO; n],
            sc: vec![(V4::ZERO, V4::ZERO); n],
            v: vec![Sv::default(); n],
            a: vec![Sv::default(); n],
            f: vec![Sv::default(); n],
            ic: vec![Body4::default(); n],
            tau: vec![V4::ZERO; n],
            mass: vec![V4::ZERO; n * n],
        }
    }

    /// Loads one sample into every lane (`v`, `a` when given).
    pub(crate) fn load_one(&mut self, q: &[f64], v: Option<&[f64]>, a: Option<&[f64]>) {
        let splat = |dst: &mut [V4], src: &[f64]| {
            dst.iter_mut().zip(src).for_each(|(d, &s)| *d = V4([s; 4]));
        };
        splat(&mut self.q, q);
        if let Some(v) = v {
            splat(&mut self.qd, v);
        }
        if let Some(a) = a {
            splat(&mut self.qdd, a);
        }
    }

    /// Loads four samples, the rows `rows[k]` of the row-major `N x n` batches, into lane `k`.
    pub(crate) fn load_four(
        &mut self,
        rows: [usize; 4],
        q: &[f64],
        v: Option<&[f64]>,
        a: Option<&[f64]>,
    ) {
        let n = self.q.len();
        let gather = |dst: &mut [V4], src: &[f64]| {
            for (j, d) in dst.iter_mut().enumerate() {
                *d = V4(rows.map(|r| src[r * n + j]));
            }
        };
        gather(&mut self.q, q);
        if let Some(v) = v {
            gather(&mut self.qd, v);
        }
        if let Some(a) = a {
            gather(&mut self.qdd, a);
        }
    }
}

/// The lane operations the recursions need, on [`X3`] and [`Sv`] values.
#[derive(Clone, Copy)]
struct Ops<L: Lanes>(L);

impl<L: Lanes> Ops<L> {
    #[inline(always)]
    fn add(self, a: X3, b: X3) -> X3 {
        let l = self.0;
        X3 {
            x: l.add(a.x, b.x),
            y: l.add(a.y, b.y),
            z: l.add(a.z, b.z),
        }
    }

    #[inline(always)]
    fn sv_add(self, a: Sv, b: Sv) -> Sv {
        Sv {
            ang: self.add(a.ang, b.ang),
            lin: self.add(a.lin, b.lin),
        }
    }

    /// `a × b`.
    #[inline(always)]
    fn cross(self, a: X3, b: X3) -> X3 {
        let l = self.0;
        X3 {
            x: l.nmadd(a.z, b.y, l.mul(a.y, b.z)),
            y: l.nmadd(a.x, b.z, l.mul(a.z, b.x)),
            z: l.nmadd(a.y, b.x, l.mul(a.x, b.y)),
        }
    }

    /// `s · a`.
    #[inline(always)]
    fn scale(self, a: X3, s: V4) -> X3 {
        let l = self.0;
        X3 {
            x: l.mul(a.x, s),
            y: l.mul(a.y, s),
            z: l.mul(a.z, s),
        }
    }

    /// `Rᵀ x` for a constant rotation `r` (rows of the matrix).
    #[inline(always)]
    fn rot_t(self, r: &Rot4, x: X3) -> X3 {
        X3 {
            x: self.dot(r[0][0], r[1][0], r[2][0], x),
            y: self.dot(r[0][1], r[1][1], r[2][1], x),
            z: self.dot(r[0][2], r[1][2], r[2][2], x),
        }
    }

    /// `R x` for a constant rotation `r`.
    #[inline(always)]
    fn rot(self, r: &Rot4, x: X3) -> X3 {
        X3 {
            x: self.dot(r[0][0], r[0][1], r[0][2], x),
            y: self.dot(r[1][0], r[1][1], r[1][2], x),
            z: self.dot(r[2][0], r[2][1], r[2][2], x),
        }
    }

    /// `(a, b, c) · x`.
    #[inline(always)]
    fn dot(self, a: V4, b: V4, c: V4, x: X3) -> V4 {
        let l = self.0;
        l.madd(c, x.z, l.madd(b, x.y, l.mul(a, x.x)))
    }

    /// Entry `(a, b)` of `t gᵀ + g tᵀ`.
    #[inline(always)]
    fn outer_sym(self, t: &X3, g: &X3, a: usize, b: usize) -> V4 {
        let l = self.0;
        l.madd(
            component(t, a),
            component(g, b),
            l.mul(component(g, a), component(t, b)),
        )
    }

    /// `Rz(q)ᵀ x`.
    #[inline(always)]
    fn rz_t(self, (s, c): (V4, V4), x: X3) -> X3 {
        let l = self.0;
        X3 {
            x: l.madd(s, x.y, l.mul(c, x.x)),
            y: l.nmadd(s, x.x, l.mul(c, x.y)),
            z: x.z,
        }
    }

    /// `Rz(q) x`.
    #[inline(always)]
    fn rz(self, (s, c): (V4, V4), x: X3) -> X3 {
        let l = self.0;
        X3 {
            x: l.nmadd(s, x.y, l.mul(c, x.x)),
            y: l.madd(s, x.x, l.mul(c, x.y)),
            z: x.z,
        }
    }

    /// A vector of the parent's frame in the joint's: `Rz(q)ᵀ Rᵀ x` (`sc` of a revolute
    /// joint), `Rᵀ x` (prismatic).
    #[inline(always)]
    fn to_child(self, r: &Rot4, sc: Option<(V4, V4)>, x: X3) -> X3 {
        let y = self.rot_t(r, x);
        match sc {
            Some(sc) => self.rz_t(sc, y),
            None => y,
        }
    }

    /// A vector of the joint's frame in the parent's: `R Rz(q) x`, `R x` (prismatic).
    #[inline(always)]
    fn to_parent(self, r: &Rot4, sc: Option<(V4, V4)>, x: X3) -> X3 {
        match sc {
            Some(sc) => self.rot(r, self.rz(sc, x)),
            None => self.rot(r, x),
        }
    }

    /// `R K Rᵀ` of a symmetric `K` (upper triangle `xx yy zz xy xz yz`) and a constant
    /// rotation `r`.
    #[inline(always)]
    fn rotate_symmetric(self, r: &Rot4, k: [V4; 6]) -> [V4; 6] {
        let [xx, yy, zz, xy, xz, yz] = k;
        let cols = [
            X3 {
                x: xx,
                y: xy,
                z: xz,
            },
            X3 {
                x: xy,
                y: yy,
                z: yz,
            },
            X3 {
                x: xz,
                y: yz,
                z: zz,
            },
        ];
        // B = R K by columns, then (B Rᵀ)[a][b] = Σ_c B[a][c] R[b][c].
        let b = [
            self.rot(r, cols[0]),
            self.rot(r, cols[1]),
            self.rot(r, cols[2]),
        ];
        [
            self.entry(&b, 0, &r[0]),
            self.entry(&b, 1, &r[1]),
            self.entry(&b, 2, &r[2]),
            self.entry(&b, 0, &r[1]),
            self.entry(&b, 0, &r[2]),
            self.entry(&b, 1, &r[2]),
        ]
    }

    /// `Σ_c B[a][c] r[c]` for `B` given by its columns.
    #[inline(always)]
    fn entry(self, b: &[X3; 3], a: usize, r: &[V4; 3]) -> V4 {
        let l = self.0;
        l.madd(
            component(&b[2], a),
            r[2],
            l.madd(component(&b[1], a), r[1], l.mul(component(&b[0], a), r[0])),
        )
    }

    /// A rigid inertia applied to a motion: the momentum `(I_o w + h × u, m u − h × w)`.
    #[inline(always)]
    fn apply(self, b: &Body4, m: Sv) -> Sv {
        let l = self.0;
        let (w, i) = (m.ang, &b.i);
        let iw = X3 {
            x: l.madd(i[4], w.z, l.madd(i[3], w.y, l.mul(i[0], w.x))),
            y: l.madd(i[5], w.z, l.madd(i[1], w.y, l.mul(i[3], w.x))),
            z: l.madd(i[2], w.z, l.madd(i[5], w.y, l.mul(i[4], w.x))),
        };
        let hw = self.cross(b.h, w);
        Sv {
            ang: self.add(iw, self.cross(b.h, m.lin)),
            lin: X3 {
                x: l.madd(b.m, m.lin.x, l.sub(V4::ZERO, hw.x)),
                y: l.madd(b.m, m.lin.y, l.sub(V4::ZERO, hw.y)),
                z: l.madd(b.m, m.lin.z, l.sub(V4::ZERO, hw.z)),
            },
        }
    }

    /// The spatial cross product of a motion with a force, `v ×* f`.
    #[inline(always)]
    fn cross_force(self, v: Sv, f: Sv) -> Sv {
        Sv {
            ang: self.add(self.cross(v.ang, f.ang), self.cross(v.lin, f.lin)),
            lin: self.cross(v.ang, f.lin),
        }
    }
}

/// Component `a` (0, 1, 2: x, y, z) of `x`.
#[inline(always)]
fn component(x: &X3, a: usize) -> V4 {
    match a {
        0 => x.x,
        1 => x.y,
        _ => x.z,
    }
}

/// A constant 3-vector in every lane.
#[inline(always)]
fn splat3<L: Lanes>(l: L, v: [f64; 3]) -> X3 {
    X3 {
        x: l.splat(v[0]),
        y: l.splat(v[1]),
        z: l.splat(v[2]),
    }
}

/// A body inertia in every lane.
#[inline(always)]
fn splat_body<L: Lanes>(l: L, b: &RigidInertia) -> Body4 {
    let r = &b.rot;
    Body4 {
        m: l.splat(b.mass),
        h: splat3(l, [b.h.x, b.h.y, b.h.z]),
        i: [
            l.splat(r[(0, 0)]),
            l.splat(r[(1, 1)]),
            l.splat(r[(2, 2)]),
            l.splat(r[(0, 1)]),
            l.splat(r[(0, 2)]),
            l.splat(r[(1, 2)]),
        ],
    }
}

/// `(sin q, cos q)` lane by lane, with the scalar function of the lanes' arithmetic (so a
/// sample's result is the same in every lane); `same` when all lanes hold one sample.
#[inline(always)]
fn sin_cos_lanes<L: Lanes>(q: V4, same: bool) -> (V4, V4) {
    if same {
        let (s, c) = sin_cos_with::<L::Arith>(q.0[0]);
        return (V4([s; 4]), V4([c; 4]));
    }
    let [a, b, c, d] = q.0;
    let (sa, ca) = sin_cos_with::<L::Arith>(a);
    let (sb, cb) = sin_cos_with::<L::Arith>(b);
    let (sc, cc) = sin_cos_with::<L::Arith>(c);
    let (sd, cd) = sin_cos_with::<L::Arith>(d);
    (V4([sa, sb, sc, sd]), V4([ca, cb, cc, cd]))
}

impl Robot {
    /// RNEA on the lanes of `ws`: torques into `ws.tau` for the positions in `ws.q`, the
    /// velocities in `ws.qd` (when `velocity`) and the accelerations in `ws.qdd` (when
    /// `acceleration`), with the gravity and payload of `options` (no friction, no wrench).
    /// `same`: every lane holds the same sample.
    #[inline(always)]
    pub(crate) fn rnea_lanes<L: Lanes>(
        &self,
        l: L,
        (velocity, acceleration, same): (bool, bool, bool),
        options: &DynamicsOptions,
        ws: &mut LaneWorkspace,
    ) {
        let o = Ops(l);
        let joints = self.joints();
        let payload = self.payload_body(options);
        let g = options.gravity();
        let a0 = Sv {
            ang: X3::default(),
            lin: splat3(l, [-g.x, -g.y, -g.z]),
        };
        for (i, j) in joints.iter().enumerate() {
            let c = &ws.joints[i];
            let (r, mut t) = (&c.r, c.t);
            let revolute = j.kind == JointKind::Revolute;
            if revolute {
                ws.sc[i] = sin_cos_lanes::<L>(ws.q[i], same);
            } else {
                // The joint frame slides along the placement's z axis.
                t = o.add(t, o.scale(c.axis(), ws.q[i]));
            }
            let sc = revolute.then_some(ws.sc[i]);
            let (vp, ap) = match j.parent {
                Some(k) => (ws.v[k], ws.a[k]),
                None => (Sv::default(), a0),
            };
            // Accelerations from the parent, plus S q̈.
            let mut ai = Sv {
                ang: o.to_child(r, sc, ap.ang),
                lin: o.to_child(r, sc, o.add(ap.lin, o.cross(ap.ang, t))),
            };
            let qdd = if acceleration { ws.qdd[i] } else { V4::ZERO };
            let vi = if velocity {
                let qd = ws.qd[i];
                let mut vi = Sv {
                    ang: o.to_child(r, sc, vp.ang),
                    lin: o.to_child(r, sc, o.add(vp.lin, o.cross(vp.ang, t))),
                };
                // v × S q̇ (before S q̇ is added, which does not change it).
                let (cx, cy) = if revolute {
                    (
                        (l.mul(vi.ang.y, qd), l.sub(V4::ZERO, l.mul(vi.ang.x, qd))),
                        (l.mul(vi.lin.y, qd), l.sub(V4::ZERO, l.mul(vi.lin.x, qd))),
                    )
                } else {
                    (
                        (V4::ZERO, V4::ZERO),
                        (l.mul(vi.ang.y, qd), l.sub(V4::ZERO, l.mul(vi.ang.x, qd))),
                    )
                };
                ai.ang.x = l.add(ai.ang.x, cx.0);
                ai.ang.y = l.add(ai.ang.y, cx.1);
                ai.lin.x = l.add(ai.lin.x, cy.0);
                ai.lin.y = l.add(ai.lin.y, cy.1);
                if revolute {
                    vi.ang.z = l.add(vi.ang.z, qd);
                } else {
                    vi.lin.z = l.add(vi.lin.z, qd);
                }
                vi
            } else {
                Sv::default()
            };
            if revolute {
                ai.ang.z = l.add(ai.ang.z, qdd);
            } else {
                ai.lin.z = l.add(ai.lin.z, qdd);
            }
            let loaded;
            let body = match payload {
                Some((tip, _)) if tip == i => {
                    loaded = splat_body(l, &self.body(i, payload));
                    &loaded
                }
                _ => &c.body,
            };
            let mut f = o.apply(body, ai);
            if velocity {
                f = o.sv_add(f, o.cross_force(vi, o.apply(body, vi)));
            }
            ws.v[i] = vi;
            ws.a[i] = ai;
            ws.f[i] = f;
        }
        // Joint torques, and the subtree forces carried to the parents, leaves to root.
        for (i, j) in joints.iter().enumerate().rev() {
            let f = ws.f[i];
            let revolute = j.kind == JointKind::Revolute;
            ws.tau[i] = if revolute { f.ang.z } else { f.lin.z };
            let Some(k) = j.parent else { continue };
            let carried = self.force_to_parent(o, i, ws, f);
            ws.f[k] = o.sv_add(ws.f[k], carried);
        }
    }

    /// CRBA on the lanes of `ws`: the mass matrix (row-major, both halves) into `ws.mass` for
    /// the positions in `ws.q`, with the payload of `options`. `same`: every lane holds the
    /// same sample.
    #[inline(always)]
    pub(crate) fn crba_lanes<L: Lanes>(
        &self,
        l: L,
        same: bool,
        options: &DynamicsOptions,
        ws: &mut LaneWorkspace,
    ) {
        let o = Ops(l);
        let joints = self.joints();
        let n = joints.len();
        let payload = self.payload_body(options);
        for (i, j) in joints.iter().enumerate() {
            if j.kind == JointKind::Revolute {
                ws.sc[i] = sin_cos_lanes::<L>(ws.q[i], same);
            }
            ws.ic[i] = match payload {
                Some((tip, _)) if tip == i => splat_body(l, &self.body(i, payload)),
                _ => ws.joints[i].body,
            };
        }
        ws.mass.fill(V4::ZERO);
        for (i, j) in joints.iter().enumerate().rev() {
            let b = ws.ic[i];
            // F = I^c S in joint i's frame, and M[i][i] = Sᵀ F.
            let (mut f, mii) = match j.kind {
                JointKind::Revolute => (
                    Sv {
                        ang: X3 {
                            x: b.i[4],
                            y: b.i[5],
                            z: b.i[2],
                        },
                        lin: X3 {
                            x: l.sub(V4::ZERO, b.h.y),
                            y: b.h.x,
                            z: V4::ZERO,
                        },
                    },
                    b.i[2],
                ),
                JointKind::Prismatic => (
                    Sv {
                        ang: X3 {
                            x: b.h.y,
                            y: l.sub(V4::ZERO, b.h.x),
                            z: V4::ZERO,
                        },
                        lin: X3 {
                            x: V4::ZERO,
                            y: V4::ZERO,
                            z: b.m,
                        },
                    },
                    b.m,
                ),
            };
            ws.mass[i * n + i] = mii;
            // Up the ancestors: carry F to each parent's frame, M[a][i] = S_aᵀ F.
            let mut k = i;
            while let Some(a) = joints[k].parent {
                f = self.force_to_parent(o, k, ws, f);
                let m = match joints[a].kind {
                    JointKind::Revolute => f.ang.z,
                    JointKind::Prismatic => f.lin.z,
                };
                ws.mass[a * n + i] = m;
                ws.mass[i * n + a] = m;
                k = a;
            }
            if let Some(p) = j.parent {
                let moved = self.inertia_to_parent(o, i, ws, &b);
                let c = &mut ws.ic[p];
                c.m = l.add(c.m, moved.m);
                c.h = o.add(c.h, moved.h);
                for (x, y) in c.i.iter_mut().zip(moved.i) {
                    *x = l.add(*x, y);
                }
            }
        }
    }

    /// The origin of joint `i`'s frame in its parent's frame, and the rotation `Rz(q)` of a
    /// revolute joint (`None` for a prismatic one), with the constant placement rotation.
    #[inline(always)]
    fn joint_transform<'w, L: Lanes>(
        &self,
        o: Ops<L>,
        i: usize,
        ws: &'w LaneWorkspace,
    ) -> (&'w Rot4, X3, Option<(V4, V4)>) {
        let c = &ws.joints[i];
        match self.joints()[i].kind {
            JointKind::Revolute => (&c.r, c.t, Some(ws.sc[i])),
            JointKind::Prismatic => (&c.r, o.add(c.t, o.scale(c.axis(), ws.q[i])), None),
        }
    }

    /// A force in joint `i`'s frame carried to its parent's frame: `(R f, R n + t × R f)`.
    #[inline(always)]
    fn force_to_parent<L: Lanes>(&self, o: Ops<L>, i: usize, ws: &LaneWorkspace, f: Sv) -> Sv {
        let (r, t, sc) = self.joint_transform(o, i, ws);
        let fl = o.to_parent(r, sc, f.lin);
        Sv {
            ang: o.add(o.to_parent(r, sc, f.ang), o.cross(t, fl)),
            lin: fl,
        }
    }

    /// A rigid inertia about joint `i`'s origin in its frame, moved to its parent's frame:
    /// `h' = R h + m t`, `I' = R I Rᵀ + (2 t·g) 1 − (t gᵀ + g tᵀ)` with `g = R h + m t / 2`.
    #[inline(always)]
    fn inertia_to_parent<L: Lanes>(
        &self,
        o: Ops<L>,
        i: usize,
        ws: &LaneWorkspace,
        b: &Body4,
    ) -> Body4 {
        let l = o.0;
        let (r, t, sc) = self.joint_transform(o, i, ws);
        let [xx, yy, zz, xy, xz, yz] = b.i;
        // K = Rz I Rzᵀ, then R K Rᵀ.
        let (k, h) = match sc {
            Some((s, c)) => {
                let c2 = l.nmadd(s, s, l.mul(c, c));
                let s2 = l.mul(l.add(c, c), s);
                let half = l.splat(0.5);
                let mean = l.mul(l.add(xx, yy), half);
                let diff = l.mul(l.sub(xx, yy), half);
                let k = [
                    l.nmadd(xy, s2, l.madd(diff, c2, mean)),
                    l.madd(xy, s2, l.nmadd(diff, c2, mean)),
                    zz,
                    l.madd(diff, s2, l.mul(xy, c2)),
                    l.nmadd(s, yz, l.mul(c, xz)),
                    l.madd(s, xz, l.mul(c, yz)),
                ];
                (k, o.rz((s, c), b.h))
            }
            None => (b.i, b.h),
        };
        let rkr = o.rotate_symmetric(r, k);
        let hr = o.rot(r, h);
        let mt = o.scale(t, b.m);
        let g = o.add(hr, o.scale(mt, l.splat(0.5)));
        let d = l.mul(
            l.splat(2.0),
            l.madd(t.z, g.z, l.madd(t.y, g.y, l.mul(t.x, g.x))),
        );
        Body4 {
            m: b.m,
            h: o.add(hr, mt),
            i: [
                l.sub(l.add(rkr[0], d), o.outer_sym(&t, &g, 0, 0)),
                l.sub(l.add(rkr[1], d), o.outer_sym(&t, &g, 1, 1)),
                l.sub(l.add(rkr[2], d), o.outer_sym(&t, &g, 2, 2)),
                l.sub(rkr[3], o.outer_sym(&t, &g, 0, 1)),
                l.sub(rkr[4], o.outer_sym(&t, &g, 0, 2)),
                l.sub(rkr[5], o.outer_sym(&t, &g, 1, 2)),
            ],
        }
    }
}
