//! The articulated-body algorithm for `K` trials in lockstep.

use super::lane::{Lane, M3, V3};
use super::model::BatchModel;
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

/// Forward dynamics of `K` trials at once: lane `l` of the result is,
/// bit for bit, what [`crate::aba`] returns for lane `l`'s model and inputs
/// (`q[i].0[l]` is joint `i` of trial `l`). Every lane performs the scalar
/// algorithm's floating-point operations in the scalar order (see
/// [`super::lane`]), so neither the batch width nor the other lanes can
/// change a lane's numbers.
///
/// The kernel runs under `pulp`'s runtime dispatch, so the lane loops are
/// compiled for the best instruction set the machine has among AVX2+FMA
/// (x86-64-v3) and the baseline (SSE2); FMA is never used for `a * b + c`
/// since Rust does not contract floating-point expressions.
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
    let failed = pulp::Arch::new().dispatch(AbaOp { model, data: &mut *data, q, qd, tau });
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
/// lane: the sines and cosines come from libm one lane at a time (there is
/// no vector form with the same bits), the products are lane-wise.
#[inline(always)]
fn update_placements<const K: usize>(model: &BatchModel<K>, data: &mut BatchData<K>, q: &[Lane<K>]) {
    for i in 0..model.nv() {
        let joint = model.structure.joint(i);
        let r = &model.placement_rot[i];
        let trans = model.placement_trans[i];
        data.x_parent[i] = match joint.kind {
            JointKind::Revolute => {
                let (aligned, sign) = joint.alignment();
                let mut s = Lane::splat(0.0);
                let mut c = Lane::splat(0.0);
                for l in 0..K {
                    let (sl, cl) = (q[i].0[l] * sign).sin_cos();
                    s.0[l] = sl;
                    c.0[l] = cl;
                }
                let rot = match aligned {
                    Some(2) => {
                        let (c0, c1) = (r.column(0), r.column(1));
                        M3::from_columns([c0.scale(c) + c1.scale(s), c1.scale(c) - c0.scale(s), r.column(2)])
                    }
                    Some(0) => {
                        let (c1, c2) = (r.column(1), r.column(2));
                        M3::from_columns([r.column(0), c1.scale(c) + c2.scale(s), c2.scale(c) - c1.scale(s)])
                    }
                    Some(_) => {
                        let (c0, c2) = (r.column(0), r.column(2));
                        M3::from_columns([c0.scale(c) - c2.scale(s), r.column(1), c2.scale(c) + c0.scale(s)])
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

/// The three passes of [`crate::aba`] (RBDA table 7.1), lane-wise.
#[inline(always)]
fn aba_kernel<const K: usize>(
    model: &BatchModel<K>,
    data: &mut BatchData<K>,
    q: &[Lane<K>],
    qd: &[Lane<K>],
    tau: &[Lane<K>],
) -> LaneMask {
    let n = model.nv();
    update_placements(model, data, q);
    // Pass 1: velocities, velocity-product accelerations, bias forces.
    for i in 0..n {
        let s = &model.subspaces[i];
        let vj = s.scale(qd[i]);
        let v = match model.structure.parent(i) {
            Some(p) => data.x_parent[i].inv_act_motion(&data.v[p]).add(&vj),
            None => vj,
        };
        data.v[i] = v;
        data.c[i] = v.cross(&vj);
        let inertia = &model.inertias[i];
        data.ia[i] = model.rigid_ia[i];
        data.pa[i] = v.cross_force(&inertia.apply(&v));
    }
    // Pass 2: articulated inertias and bias forces, inwards.
    data.failure = [None; K];
    let mut failed = LaneMask::NONE;
    for i in (0..n).rev() {
        let s = &model.subspaces[i];
        let u = data.ia[i].apply(s);
        let d = s.dot(&u) + model.armature[i];
        if d.0.iter().any(|&dl| singular(dl)) {
            for l in 0..K {
                let dl = d.0[l];
                if singular(dl) && data.failure[l].is_none() {
                    data.failure[l] = Some((i, dl));
                    failed = failed.with(l);
                }
            }
        }
        let uu = tau[i] - s.dot(&data.pa[i]);
        data.u[i] = u;
        data.d[i] = d;
        data.uu[i] = uu;
        if let Some(p) = model.structure.parent(i) {
            let ia = data.ia[i].sub_outer(&u, d);
            let pa = data.pa[i].add(&ia.apply(&data.c[i])).add(&u.scale(uu / d));
            let x = &data.x_parent[i];
            let moved = ia.transformed(x);
            let pmoved = x.act_force(&pa);
            data.ia[p].add_assign(&moved);
            data.pa[p] = data.pa[p].add(&pmoved);
        }
    }
    // Pass 3: accelerations, outwards.
    let a0 = base_acceleration::<K>(model.structure.gravity());
    for i in 0..n {
        let s = &model.subspaces[i];
        let ap = match model.structure.parent(i) {
            Some(p) => data.x_parent[i].inv_act_motion(&data.a[p]),
            None => data.x_parent[i].inv_act_motion(&a0),
        };
        let a = ap.add(&data.c[i]);
        let qdd = (data.uu[i] - a.dot(&data.u[i])) / data.d[i];
        data.qdd[i] = qdd;
        data.a[i] = a.add(&s.scale(qdd));
    }
    failed
}
