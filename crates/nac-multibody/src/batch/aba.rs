//! The articulated-body algorithm for `K` trials in lockstep.

use super::lane::{Lane, M3, V3};
use super::model::BatchModel;
use super::sincos::sin_cos;
use super::spatial::{BArticulated, BForce, BMotion, BSe3, base_acceleration};
use crate::{DynamicsError, JointKind};

/// A set of lanes (bit `l` for lane `l`; batches have at most 64 lanes).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct LaneMask(pub u64);

impl LaneMask {
    /// No lane.
    pub const NONE: LaneMask = LaneMask(0);

    /// Whether lane `l` is in the set.
    #[inline]
    pub fn contains(self, l: usize) -> bool {
        self.0 >> l & 1 == 1
    }

    /// Whether the set is empty.
    #[inline]
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The set with lane `l` added.
    #[inline]
    pub fn with(self, l: usize) -> Self {
        LaneMask(self.0 | 1 << l)
    }
}

/// The preallocated workspace of [`aba_batch`] for a [`BatchModel`] (the
/// batched counterpart of [`crate::Data`]). Built once; the algorithm
/// allocates nothing.
#[derive(Clone, Debug)]
pub struct BatchData<const K: usize> {
    x_parent: Vec<BSe3<K>>,
    v: Vec<BMotion<K>>,
    c: Vec<BMotion<K>>,
    a: Vec<BMotion<K>>,
    ia: Vec<BArticulated<K>>,
    pa: Vec<BForce<K>>,
    u: Vec<BForce<K>>,
    d: Vec<Lane<K>>,
    uu: Vec<Lane<K>>,
    qdd: Vec<Lane<K>>,
    /// Whether body `i`'s articulated inertia has received a child's yet in
    /// this call (until then it is the model's rigid inertia).
    grown: Vec<bool>,
    /// Per lane, the first joint (in the inward pass's order, as the scalar
    /// ABA meets it) whose articulated inertia was not positive, and its value.
    failure: [Option<(usize, f64)>; K],
}

impl<const K: usize> BatchData<K> {
    /// The workspace for `model`.
    pub fn new(model: &BatchModel<K>) -> Self {
        let n = model.nv();
        Self {
            x_parent: vec![BSe3::default(); n],
            v: vec![BMotion::default(); n],
            c: vec![BMotion::default(); n],
            a: vec![BMotion::default(); n],
            ia: vec![BArticulated::default(); n],
            pa: vec![BForce::default(); n],
            u: vec![BForce::default(); n],
            d: vec![Lane::splat(0.0); n],
            uu: vec![Lane::splat(0.0); n],
            qdd: vec![Lane::splat(0.0); n],
            grown: vec![false; n],
            failure: [None; K],
        }
    }

    /// The accelerations of the last [`aba_batch`] call, one lane vector per
    /// joint.
    pub fn qdd(&self) -> &[Lane<K>] {
        &self.qdd
    }

    /// The error the scalar [`crate::aba`] returns for lane `l`'s inputs of
    /// the last [`aba_batch`] call, if it fails.
    pub fn lane_error(&self, l: usize) -> Option<DynamicsError> {
        self.failure
            .get(l)
            .copied()
            .flatten()
            .map(|(index, value)| DynamicsError::SingularArticulatedInertia { index, value })
    }
}

/// Forward dynamics of `K` trials at once: lane `l` of the result is what
/// [`crate::aba`] returns for lane `l`'s model and inputs, to rounding
/// (`q[i].0[l]` is joint `i` of trial `l`; see [`super`] for how the two
/// differ). Every lane performs the same operations whatever `K` is, so
/// neither the batch width nor the other lanes can change a lane's numbers.
///
/// The kernel runs under `pulp`'s runtime dispatch, so the lane loops are
/// compiled for the best instruction set the machine has among AVX2+FMA
/// (x86-64-v3) and the baseline (SSE2, where a fused multiply-add is a
/// libm call with the same result).
///
/// A lane whose articulated inertia is not positive at some joint (the
/// scalar ABA's error) is reported in the returned mask, with its error in
/// [`BatchData::lane_error`]; its accelerations are meaningless, the other
/// lanes are unaffected.
///
/// # Errors
/// [`DynamicsError::Dimension`] if an input does not have one lane vector
/// per joint.
pub fn aba_batch<'d, const K: usize>(
    model: &BatchModel<K>,
    data: &'d mut BatchData<K>,
    q: &[Lane<K>],
    qd: &[Lane<K>],
    tau: &[Lane<K>],
) -> Result<(&'d [Lane<K>], LaneMask), DynamicsError> {
    let n = model.nv();
    for (what, x) in [("q", q), ("qd", qd), ("tau", tau)] {
        if x.len() != n {
            return Err(DynamicsError::Dimension { what, expected: n, got: x.len() });
        }
    }
    if data.qdd.len() != n {
        return Err(DynamicsError::Dimension { what: "batch workspace", expected: n, got: data.qdd.len() });
    }
    let failed = super::dispatch::<K, _>(AbaOp { model, data: &mut *data, q, qd, tau });
    Ok((&data.qdd, failed))
}

struct AbaOp<'a, const K: usize> {
    model: &'a BatchModel<K>,
    data: &'a mut BatchData<K>,
    q: &'a [Lane<K>],
    qd: &'a [Lane<K>],
    tau: &'a [Lane<K>],
}

impl<const K: usize> pulp::WithSimd for AbaOp<'_, K> {
    type Output = LaneMask;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> LaneMask {
        aba_kernel(self.model, self.data, self.q, self.qd, self.tau)
    }
}

/// The placement of every body in its parent, `Joint::transform(q)` lane by
/// lane, with the sines and cosines as vectors ([`sin_cos`]).
#[inline(always)]
pub(super) fn update_placements<const K: usize>(model: &BatchModel<K>, x_parent: &mut [BSe3<K>], q: &[Lane<K>]) {
    for i in 0..model.nv() {
        let joint = model.structure.joint(i);
        let r = &model.placement_rot[i];
        let trans = model.placement_trans[i];
        x_parent[i] = match joint.kind {
            JointKind::Revolute => {
                let (aligned, sign) = joint.alignment();
                let (s, c) = sin_cos(q[i] * Lane::splat(sign));
                let rot = match aligned {
                    Some(2) => {
                        let (c0, c1) = (r.column(0), r.column(1));
                        M3::from_columns([c1.scale_add(s, &c0.scale(c)), (-c0).scale_add(s, &c1.scale(c)), r.column(2)])
                    }
                    Some(0) => {
                        let (c1, c2) = (r.column(1), r.column(2));
                        M3::from_columns([r.column(0), c2.scale_add(s, &c1.scale(c)), (-c1).scale_add(s, &c2.scale(c))])
                    }
                    Some(_) => {
                        let (c0, c2) = (r.column(0), r.column(2));
                        M3::from_columns([(-c2).scale_add(s, &c0.scale(c)), r.column(1), c0.scale_add(s, &c2.scale(c))])
                    }
                    None => r.mul_mat(&rot_axis_angle(&V3::splat(joint.axis()), s, c)),
                };
                BSe3 { rot, trans }
            }
            JointKind::Prismatic => BSe3 { rot: *r, trans: trans + model.prismatic_dir[i].scale(q[i]) },
        };
    }
}

/// `nac_spatial::rot_axis_angle` (Rodrigues' formula) from the sine and
/// cosine, entry by entry in its order.
#[inline(always)]
fn rot_axis_angle<const K: usize>(axis: &V3<K>, s: Lane<K>, c: Lane<K>) -> M3<K> {
    let t = Lane::splat(1.0) - c;
    let (x, y, z) = (axis.x, axis.y, axis.z);
    M3::from_rows([
        [t * x * x + c, t * x * y - s * z, t * x * z + s * y],
        [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
        [t * x * z - s * y, t * y * z + s * x, t * z * z + c],
    ])
}

/// The scalar ABA's test of a joint inertia `D_i`.
#[inline(always)]
fn singular(d: f64) -> bool {
    d.is_nan() || d <= 0.0
}

/// The three passes of [`crate::aba`] (RBDA table 7.1), lane-wise, with a
/// revolute joint about a coordinate axis (`S = sign e_k`) read off the
/// articulated inertia's columns: `U = I^A S` is `sign` times column `k` of
/// `[A; B^T]`, `D = A_kk + Ia`, `S^T p^A = sign p^A_k`, and `S qd` touches one
/// component. Each body's articulated inertia starts as its rigid inertia,
/// read from the model until a child adds to it (no copy per call).
#[inline(always)]
fn aba_kernel<const K: usize>(
    model: &BatchModel<K>,
    data: &mut BatchData<K>,
    q: &[Lane<K>],
    qd: &[Lane<K>],
    tau: &[Lane<K>],
) -> LaneMask {
    let n = model.nv();
    update_placements(model, &mut data.x_parent, q);
    // Pass 1: velocities, velocity-product accelerations, bias forces.
    for i in 0..n {
        let v = match model.structure.parent(i) {
            Some(p) => data.x_parent[i].inv_act_motion(&data.v[p]),
            None => BMotion::default(),
        };
        let (v, c) = match model.revolute_axis[i] {
            Some((k, sign)) => {
                let w = qd[i] * Lane::splat(sign);
                let v = BMotion { ang: v.ang.add_to(k, w), lin: v.lin };
                // v x (w e_k) for both halves: e_k picks the cross product's terms.
                let c = BMotion { ang: cross_axis(&v.ang, k, w), lin: cross_axis(&v.lin, k, w) };
                (v, c)
            }
            None => {
                let vj = model.subspaces[i].scale(qd[i]);
                let v = v.add(&vj);
                (v, v.cross(&vj))
            }
        };
        data.v[i] = v;
        data.c[i] = c;
        data.pa[i] = v.cross_force(&model.inertias[i].apply(&v));
        data.grown[i] = false;
    }
    // Pass 2: articulated inertias and bias forces, inwards.
    data.failure = [None; K];
    let mut failed = LaneMask::NONE;
    for i in (0..n).rev() {
        let ia = if data.grown[i] { &data.ia[i] } else { &model.rigid_ia[i] };
        let (u, d, uu) = match model.revolute_axis[i] {
            Some((k, sign)) => {
                let sign = Lane::splat(sign);
                let u = BForce { ang: ia.a.column(k).scale(sign), lin: ia.b.row(k).scale(sign) };
                (u, ia.a.diagonal(k) + model.armature[i], tau[i] - sign * data.pa[i].ang.get(k))
            }
            None => {
                let s = &model.subspaces[i];
                let u = ia.apply(s);
                (u, s.dot(&u) + model.armature[i], tau[i] - s.dot(&data.pa[i]))
            }
        };
        if d.0.iter().any(|&dl| singular(dl)) {
            for l in 0..K {
                let dl = d.0[l];
                if singular(dl) && data.failure[l].is_none() {
                    data.failure[l] = Some((i, dl));
                    failed = failed.with(l);
                }
            }
        }
        data.u[i] = u;
        data.d[i] = d;
        data.uu[i] = uu;
        if let Some(p) = model.structure.parent(i) {
            let ia = ia.sub_outer(&u, d);
            let pa = data.pa[i].add(&ia.apply(&data.c[i])).add(&u.scale(uu / d));
            let x = &data.x_parent[i];
            let moved = ia.transformed(x);
            let base = if data.grown[p] { &data.ia[p] } else { &model.rigid_ia[p] };
            data.ia[p] = base.add(&moved);
            data.grown[p] = true;
            data.pa[p] = data.pa[p].add(&x.act_force(&pa));
        }
    }
    // Pass 3: accelerations, outwards.
    let a0 = base_acceleration::<K>(model.structure.gravity());
    for i in 0..n {
        let ap = match model.structure.parent(i) {
            Some(p) => data.x_parent[i].inv_act_motion(&data.a[p]),
            None => data.x_parent[i].inv_act_motion(&a0),
        };
        let a = ap.add(&data.c[i]);
        let qdd = (data.uu[i] - a.dot(&data.u[i])) / data.d[i];
        data.qdd[i] = qdd;
        data.a[i] = match model.revolute_axis[i] {
            Some((k, sign)) => BMotion { ang: a.ang.add_to(k, qdd * Lane::splat(sign)), lin: a.lin },
            None => a.add(&model.subspaces[i].scale(qdd)),
        };
    }
    failed
}

/// `v x (w e_k)`: `(v_y w, -v_x w, 0)` for `k = 2`, and so on.
#[inline(always)]
pub(super) fn cross_axis<const K: usize>(v: &V3<K>, k: usize, w: Lane<K>) -> V3<K> {
    let zero = Lane::splat(0.0);
    match k {
        0 => V3 { x: zero, y: v.z * w, z: -(v.y * w) },
        1 => V3 { x: -(v.z * w), y: zero, z: v.x * w },
        _ => V3 { x: v.y * w, y: -(v.x * w), z: zero },
    }
}
