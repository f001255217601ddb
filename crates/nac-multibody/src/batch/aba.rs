//! The articulated-body algorithm for `K` trials in lockstep.

use super::axial::AxialJoint;
use super::lane::{Lane, M3, V3};
use super::model::BatchModel;
use super::sincos::sin_cos;
use super::spatial::{
    BArticulated, BForce, BInertia, BMotion, BSe3, base_acceleration, translated_a, translation_of_b, translation_of_c,
};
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
    poses: Poses<K>,
    v: Vec<BMotion<K>>,
    c: Vec<BMotion<K>>,
    a: Vec<BMotion<K>>,
    ia: Vec<BArticulated<K>>,
    pa: Vec<BForce<K>>,
    u: Vec<BForce<K>>,
    /// `1 / D_i`.
    d_inv: Vec<Lane<K>>,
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
            poses: Poses::new(n),
            v: vec![BMotion::default(); n],
            c: vec![BMotion::default(); n],
            a: vec![BMotion::default(); n],
            ia: vec![BArticulated::default(); n],
            pa: vec![BForce::default(); n],
            u: vec![BForce::default(); n],
            d_inv: vec![Lane::splat(0.0); n],
            uu: vec![Lane::splat(0.0); n],
            qdd: vec![Lane::splat(0.0); n],
            failure: [None; K],
        }
    }

    /// Whether every buffer has one entry per joint of an `n`-joint model.
    #[inline(always)]
    fn holds(&self, n: usize) -> bool {
        let lens = [self.v.len(), self.c.len(), self.a.len(), self.ia.len(), self.u.len()];
        let more = [self.pa.len(), self.d_inv.len(), self.uu.len(), self.qdd.len()];
        self.poses.holds(n) && lens.iter().chain(&more).all(|&len| len == n)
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
    if !data.holds(n) {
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

/// Body `i`'s placement in its parent at joint position `q`,
/// `Joint::transform(q)` lane by lane, with the sines and cosines as vectors
/// ([`sin_cos`]).
#[inline(always)]
fn placement<const K: usize>(model: &BatchModel<K>, i: usize, q: Lane<K>) -> BSe3<K> {
    let joint = model.structure.joint(i);
    let r = &model.placement_rot[i];
    let trans = model.placement_trans[i];
    match joint.kind {
        JointKind::Revolute => {
            let (aligned, sign) = joint.alignment();
            let (s, c) = sin_cos(q * Lane::splat(sign));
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
        JointKind::Prismatic => BSe3 { rot: *r, trans: trans + model.prismatic_dir[i].scale(q) },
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
/// component. A leaf's articulated inertia is read from the model's rigid
/// one, and the first child the inward pass meets (the last in index order,
/// [`BatchModel`]'s `first_child`) starts its parent's from the parent's
/// rigid inertia: no copy per call and no per-call flags.
#[inline(always)]
fn aba_kernel<const K: usize>(
    model: &BatchModel<K>,
    data: &mut BatchData<K>,
    q: &[Lane<K>],
    qd: &[Lane<K>],
    tau: &[Lane<K>],
) -> LaneMask {
    let n = model.nv();
    data.poses.update(model, q);
    data.failure = [None; K];
    // Every table cut to the `n` joints once, so that indexing one by a
    // joint `i < n` in the loops below needs no bounds check (only the
    // parents' entries are checked).
    let parent = &model.structure.parents()[..n];
    let rev = &model.revolute_axis[..n];
    let axial = &model.axial[..n];
    let subspaces = &model.subspaces[..n];
    let inertias = &model.inertias[..n];
    let rigid_ia = &model.rigid_ia[..n];
    let armature = &model.armature[..n];
    let leaf = &model.leaf[..n];
    let first_child = &model.first_child[..n];
    let (qd, tau) = (&qd[..n], &tau[..n]);
    let BatchData { poses, v, c, a, ia, pa, u, d_inv, uu, qdd, failure } = data;
    let (sc, xp) = poses.cut(n);
    let (v, c, a, ia, pa) = (&mut v[..n], &mut c[..n], &mut a[..n], &mut ia[..n], &mut pa[..n]);
    let (u, d_inv, uu, qdd) = (&mut u[..n], &mut d_inv[..n], &mut uu[..n], &mut qdd[..n]);
    // Pass 1: velocities, velocity-product accelerations, bias forces.
    for i in 0..n {
        let vp = match parent[i] {
            Some(p) => motion_in_child(&axial[i], &sc[i], &xp[i], &v[p]),
            None => BMotion::default(),
        };
        let (vi, ci, pi) = velocity_step(rev[i], &subspaces[i], &inertias[i], vp, qd[i]);
        v[i] = vi;
        c[i] = ci;
        pa[i] = pi;
    }
    // Pass 2: articulated inertias and bias forces, inwards.
    let mut failed = LaneMask::NONE;
    for i in (0..n).rev() {
        let iai = if leaf[i] { &rigid_ia[i] } else { &ia[i] };
        let pai = &pa[i];
        let (ui, di, uui) = joint_inertia(rev[i], &subspaces[i], armature[i], iai, pai, tau[i]);
        failed = note_failures(failure, failed, i, di);
        let inv = Lane::splat(1.0) / di;
        if let Some(p) = parent[i] {
            match &axial[i] {
                Some(ax) => {
                    let pm = blockwise_bias(ax, &sc[i], iai, pai, &c[i], &ui, inv, uui);
                    pa[p] = pa[p].add(&pm);
                    blockwise_to_parent(ax, &sc[i], leaf[i], first_child[i], i, p, ia, rigid_ia, &ui, inv);
                }
                _ => {
                    let (moved, pm) = to_parent(&axial[i], &sc[i], &xp[i], iai, pai, &c[i], &ui, inv, uui);
                    let base = if first_child[i] { &rigid_ia[p] } else { &ia[p] };
                    ia[p] = base.add(&moved);
                    pa[p] = pa[p].add(&pm);
                }
            }
        }
        u[i] = ui;
        d_inv[i] = inv;
        uu[i] = uui;
    }
    // Pass 3: accelerations, outwards.
    let a0 = base_acceleration::<K>(model.structure.gravity());
    for i in 0..n {
        let ap = match parent[i] {
            Some(p) => &a[p],
            None => &a0,
        };
        let ap = motion_in_child(&axial[i], &sc[i], &xp[i], ap);
        let (qddi, ai) = acceleration_step(rev[i], &subspaces[i], ap, &c[i], &u[i], uu[i], d_inv[i]);
        qdd[i] = qddi;
        a[i] = ai;
    }
    failed
}

/// Motion `m` of a body's parent in the body's coordinates
/// (`Se3::inv_act_motion` of its pose): by the split transform `axial` at
/// `(sin, cos)` `sc` where the joint has one, else by the pose `x`.
#[inline(always)]
pub(super) fn motion_in_child<const K: usize>(
    axial: &Option<AxialJoint<K>>,
    sc: &(Lane<K>, Lane<K>),
    x: &BSe3<K>,
    m: &BMotion<K>,
) -> BMotion<K> {
    match axial {
        Some(ax) => ax.inv_act_motion(sc, m),
        None => x.inv_act_motion(m),
    }
}

/// Body `i`'s velocity `v = X v_parent + S qd` (given `X v_parent`), its
/// velocity-product acceleration `c = v x S qd` and bias force
/// `p = v x* I v`.
#[inline(always)]
fn velocity_step<const K: usize>(
    rev: Option<(usize, f64)>,
    subspace: &BMotion<K>,
    inertia: &BInertia<K>,
    v: BMotion<K>,
    qd: Lane<K>,
) -> (BMotion<K>, BMotion<K>, BForce<K>) {
    let (v, c) = match rev {
        Some((k, sign)) => {
            let w = qd * Lane::splat(sign);
            let v = BMotion { ang: v.ang.add_to(k, w), lin: v.lin };
            // v x (w e_k) for both halves: e_k picks the cross product's terms.
            let c = BMotion { ang: cross_axis(&v.ang, k, w), lin: cross_axis(&v.lin, k, w) };
            (v, c)
        }
        None => {
            let vj = subspace.scale(qd);
            let v = v.add(&vj);
            (v, v.cross(&vj))
        }
    };
    let pa = v.cross_force(&inertia.apply(&v));
    (v, c, pa)
}

/// Joint `i`'s `U = I^A S`, `D = S^T U + Ia` and `u = tau - S^T p^A`.
#[inline(always)]
fn joint_inertia<const K: usize>(
    rev: Option<(usize, f64)>,
    subspace: &BMotion<K>,
    armature: Lane<K>,
    ia: &BArticulated<K>,
    pa: &BForce<K>,
    tau: Lane<K>,
) -> (BForce<K>, Lane<K>, Lane<K>) {
    match rev {
        Some((k, sign)) => {
            let sign = Lane::splat(sign);
            let u = BForce { ang: ia.a.column(k).scale(sign), lin: ia.b.row(k).scale(sign) };
            (u, ia.a.diagonal(k) + armature, tau - sign * pa.ang.get(k))
        }
        None => {
            let u = ia.apply(subspace);
            (u, subspace.dot(&u) + armature, tau - subspace.dot(pa))
        }
    }
}

/// What body `i` adds to its parent, in the parent's coordinates:
/// `X^* (I^A - U U^T / D) X^-1` and `X^* (p^A + I^a c + U u / D)`, given
/// `1 / D` (one division per joint, shared with the acceleration pass).
/// The inward pass calls it for joints without a split transform only
/// (the others go block by block, [`blockwise_to_parent`]); it still takes
/// either kind, since narrowing it to the general transform made the
/// compiler lay the kernel out about 1-2 % slower (2M `kernel_loop aba4`
/// calls, interleaved runs).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn to_parent<const K: usize>(
    axial: &Option<AxialJoint<K>>,
    sc: &(Lane<K>, Lane<K>),
    x: &BSe3<K>,
    ia: &BArticulated<K>,
    pa: &BForce<K>,
    c: &BMotion<K>,
    u: &BForce<K>,
    d_inv: Lane<K>,
    uu: Lane<K>,
) -> (BArticulated<K>, BForce<K>) {
    let ia = ia.sub_outer(u, d_inv);
    // A joint with a split transform turns about `z`, so its `c = v x S qd`
    // has no `z` components (`velocity_step`): the products with them,
    // exact zeros, are left out.
    let ic = if axial.is_some() { ia.apply_planar(c) } else { ia.apply(c) };
    let pa = pa.add(&ic).add(&u.scale(uu * d_inv));
    (articulated_in_parent(axial, sc, x, &ia), force_in_parent(axial, sc, x, &pa))
}

/// The bias force body `i` adds to its parent, `X^* (p^A + I^a c + U u / D)`,
/// for a joint with a split transform: [`to_parent`]'s operations, with
/// `I^a`'s entries formed here (and again, block by block, in
/// [`blockwise_to_parent`]) rather than kept.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn blockwise_bias<const K: usize>(
    ax: &AxialJoint<K>,
    sc: &(Lane<K>, Lane<K>),
    ia: &BArticulated<K>,
    pa: &BForce<K>,
    c: &BMotion<K>,
    u: &BForce<K>,
    d_inv: Lane<K>,
    uu: Lane<K>,
) -> BForce<K> {
    let projected = ia.sub_outer(u, d_inv);
    let pa = pa.add(&projected.apply_planar(c)).add(&u.scale(uu * d_inv));
    ax.act_force(sc, &pa)
}

/// `ia[p] = base + X^* (I^A - U U^T / D) X^-1` for a joint with a split
/// transform, block by block: `C`, `B`, `A` one after the other, each
/// formed from body `i`'s articulated inertia in memory, rotated, turned,
/// translated (from the blocks before it, [`BArticulated::translated`]'s
/// terms) and added into the parent's. The compiler fences keep the
/// blocks' loads and stores in that order, so that few lane vectors are
/// live at a time: 16 vector registers hold neither the 21 of a whole
/// inertia nor two blocks with their temporaries, and without the fences
/// the compiler interleaves the blocks and spills (measured in
/// docs/benchmarks.md). The fences emit no instruction. The same operations
/// per entry as [`to_parent`] and `add`, so the same bits.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn blockwise_to_parent<const K: usize>(
    ax: &AxialJoint<K>,
    sc: &(Lane<K>, Lane<K>),
    leaf: bool,
    first_child: bool,
    i: usize,
    p: usize,
    ia: &mut [BArticulated<K>],
    rigid_ia: &[BArticulated<K>],
    u: &BForce<K>,
    d_inv: Lane<K>,
) {
    use std::sync::atomic::{Ordering, compiler_fence};
    let (un, uf) = (&u.ang, &u.lin);
    let (wn, wf) = (un.scale(d_inv), uf.scale(d_inv));
    // Parents come before their children, so `p < i`.
    let (before, from_i) = ia.split_at_mut(i);
    let own = if leaf { &rigid_ia[i] } else { &from_i[0] };
    let (dst, rigid) = (&mut before[p], &rigid_ia[p]);
    compiler_fence(Ordering::SeqCst);
    let c = ax.transform_sym_block(sc, &own.c.sub_outer(&wf, uf));
    dst.c = if first_child { rigid.c.add(&c) } else { dst.c.add(&c) };
    let t = ax.translation();
    let terms_c = t.map(|t| translation_of_c(t, &c));
    compiler_fence(Ordering::SeqCst);
    let mut b = ax.transform_general_block(sc, &own.b.sub_outer(&wn, uf));
    let terms_b = t.map(|t| translation_of_b(t, &b));
    if let Some((tc, _)) = &terms_c {
        b += *tc;
    }
    dst.b = if first_child { rigid.b + b } else { dst.b + b };
    compiler_fence(Ordering::SeqCst);
    let mut a = ax.transform_sym_block(sc, &own.a.sub_outer(&wn, un));
    if let (Some((_, tct)), Some(tb)) = (&terms_c, &terms_b) {
        a = translated_a(&a, tb, tct);
    }
    dst.a = if first_child { rigid.a.add(&a) } else { dst.a.add(&a) };
    compiler_fence(Ordering::SeqCst);
}

/// Articulated inertia `ia` of a body in its parent's coordinates
/// (`X^* I X^-1` of its pose): by the split transform `axial` at
/// `(sin, cos)` `sc` where the joint has one, else by the pose `x`.
#[inline(always)]
fn articulated_in_parent<const K: usize>(
    axial: &Option<AxialJoint<K>>,
    sc: &(Lane<K>, Lane<K>),
    x: &BSe3<K>,
    ia: &BArticulated<K>,
) -> BArticulated<K> {
    match axial {
        Some(ax) => ax.transform_articulated(sc, ia),
        None => ia.transformed(x),
    }
}

/// Force `f` on a body in its parent's coordinates (`Se3::act_force` of
/// its pose): by the split transform `axial` at `(sin, cos)` `sc` where the
/// joint has one, else by the pose `x`.
#[inline(always)]
pub(super) fn force_in_parent<const K: usize>(
    axial: &Option<AxialJoint<K>>,
    sc: &(Lane<K>, Lane<K>),
    x: &BSe3<K>,
    f: &BForce<K>,
) -> BForce<K> {
    match axial {
        Some(ax) => ax.act_force(sc, f),
        None => x.act_force(f),
    }
}

/// Records the lanes whose joint inertia `d` at joint `i` is not positive
/// (the first such joint per lane, in the inward pass's order).
#[allow(clippy::neg_cmp_op_on_partial_ord)] // `!(d > 0)` is meant: true for NaN
#[inline(always)]
fn note_failures<const K: usize>(
    failure: &mut [Option<(usize, f64)>; K],
    mut failed: LaneMask,
    i: usize,
    d: Lane<K>,
) -> LaneMask {
    // `!(d > 0)` is `singular(d)` (NaN included), without the short
    // circuit, so that the test of all lanes is one vector comparison.
    if d.0.iter().fold(false, |any, &dl| any | !(dl > 0.0)) {
        for l in 0..K {
            let dl = d.0[l];
            if singular(dl) && failure[l].is_none() {
                failure[l] = Some((i, dl));
                failed = failed.with(l);
            }
        }
    }
    failed
}

/// Joint `i`'s acceleration `qdd = (u - U^T a') / D` (times the stored
/// `1 / D`, so that no division waits on the outward chain) for `a' = X a_parent + c`
/// (given `X a_parent`), and body `i`'s `a = a' + S qdd`.
#[inline(always)]
fn acceleration_step<const K: usize>(
    rev: Option<(usize, f64)>,
    subspace: &BMotion<K>,
    ap: BMotion<K>,
    c: &BMotion<K>,
    u: &BForce<K>,
    uu: Lane<K>,
    d_inv: Lane<K>,
) -> (Lane<K>, BMotion<K>) {
    let a = ap.add(c);
    let qdd = (uu - a.dot(u)) * d_inv;
    let a = match rev {
        Some((k, sign)) => BMotion { ang: a.ang.add_to(k, qdd * Lane::splat(sign)), lin: a.lin },
        None => a.add(&subspace.scale(qdd)),
    };
    (qdd, a)
}

/// Each body's pose in its parent, in the form the kernels transform with:
/// `(sin theta, cos theta)` for a joint with a split transform
/// ([`super::axial`]), the pose itself for the others.
#[derive(Clone, Debug)]
pub(super) struct Poses<const K: usize> {
    /// The pose, for joints without a split transform.
    x_parent: Vec<BSe3<K>>,
    /// `(sin theta, cos theta)`, `theta = sign q`, for joints with one.
    sc: Vec<(Lane<K>, Lane<K>)>,
}

impl<const K: usize> Poses<K> {
    /// Room for `n` joints.
    pub(super) fn new(n: usize) -> Self {
        Self { x_parent: vec![BSe3::default(); n], sc: vec![(Lane::splat(0.0), Lane::splat(1.0)); n] }
    }

    /// Whether both tables have one entry per joint of an `n`-joint model.
    fn holds(&self, n: usize) -> bool {
        self.x_parent.len() == n && self.sc.len() == n
    }

    /// The first `n` entries of both tables: `(sin theta, cos theta)` per
    /// joint, and the pose per joint (each meaningful where
    /// [`BatchModel`]'s `axial` entry says).
    #[inline(always)]
    pub(super) fn cut(&self, n: usize) -> (&[(Lane<K>, Lane<K>)], &[BSe3<K>]) {
        (&self.sc[..n], &self.x_parent[..n])
    }

    /// The poses at joint positions `q` ([`placement`] for the joints
    /// without a split transform).
    #[inline(always)]
    pub(super) fn update(&mut self, model: &BatchModel<K>, q: &[Lane<K>]) {
        let n = model.nv();
        let (axial, q) = (&model.axial[..n], &q[..n]);
        let (sc, x_parent) = (&mut self.sc[..n], &mut self.x_parent[..n]);
        for i in 0..n {
            match &axial[i] {
                Some(ax) => sc[i] = sin_cos(q[i] * Lane::splat(ax.sign)),
                None => x_parent[i] = placement(model, i, q[i]),
            }
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Model;

    fn model(robot: &str) -> BatchModel<1> {
        let path = format!("{}/../../assets/robots/{robot}.urdf", env!("CARGO_MANIFEST_DIR"));
        BatchModel::new(&[Model::from_urdf_file(path).unwrap()]).unwrap()
    }

    #[test]
    fn leaves_and_first_children_follow_the_tree() {
        // A chain: only the last body is a leaf, and every body but the root
        // is its parent's only child.
        let wam = model("wam7");
        assert_eq!(wam.leaf, [false, false, false, false, false, false, true]);
        assert_eq!(wam.first_child, [false, true, true, true, true, true, true]);
        // A tree: bodies 1 and 3 hang from 0, 2 from 1. The inward pass meets
        // 3 before 1, so 3 starts body 0's articulated inertia.
        let mut b = crate::ModelBuilder::new("tree");
        let phi = nac_spatial::Vec10::from_column_slice(&[1.0, 0.0, 0.0, 0.0, 0.1, 0.1, 0.1, 0.0, 0.0, 0.0]);
        let place = nac_spatial::Se3::from_translation(nac_spatial::Vec3::new(0.0, 0.0, 0.3));
        for (k, parent) in [None, Some(0), Some(1), Some(0)].into_iter().enumerate() {
            let kind = crate::JointKind::Revolute;
            let limits = crate::JointLimits::NONE;
            b.add_body(format!("b{k}"), parent, format!("j{k}"), kind, nac_spatial::Vec3::z(), place, limits, phi)
                .unwrap();
        }
        let tree = BatchModel::<1>::new(&[b.build(true).unwrap()]).unwrap();
        assert_eq!(tree.leaf, [false, false, true, true]);
        assert_eq!(tree.first_child, [false, false, true, true]);
    }
}
