//! Slotine-Li inverse dynamics and its adjoint for `K` trials in lockstep:
//! the controller's half of a closed-loop tick, as [`super::aba_batch`] is
//! the plant's.
//!
//! Each lane has its own parameters (the controllers' estimates differ and
//! change every tick), written with [`SlotineLiBatch::set_lane`]; the
//! structure (joints, placements, gravity) is the [`BatchModel`]'s.
//!
//! # One factorisation for the torque and for `b`
//! Body `i`'s Slotine-Li force is linear in its parameters,
//! `f_i = I_i alpha_i + B(I_i, v_i) w_i = A_i phi_i`, with `A_i` the body
//! regressor of `nac_spatial::BodyRegressor`: from `f_m`, `M` and the six
//! moments `n_k` (21 numbers, formed once),
//!
//! $$ A_i\phi_i = \big[\,h\times f_m + \textstyle\sum_k n_k I_k;\ \ m f_m + M h\,\big], \qquad
//!    A_i^T\rho_i = \big[\,l\cdot f_m,\ f_m\times u + M^T l,\ (u\cdot n_k)_k\,\big] $$
//!
//! for `phi_i = (m, h, I_xx, I_yy, I_zz, I_xy, I_yz, I_zx)` and
//! `rho_i = [u; l]`. The scalar [`crate::slotine_li_with_adjoint`] forms
//! `f_i` from the spatial inertia instead; the two agree to rounding
//! (tested), and a lane's numbers do not depend on `K` (tested exactly).

use super::aba::{Poses, cross_axis, force_in_parent, motion_in_child};
use super::lane::{Lane, M3, V3};
use super::model::BatchModel;
use super::spatial::{BForce, BMotion, base_acceleration};
use crate::{DynamicsError, Model};

/// The per-lane parameters and the preallocated workspace of
/// [`SlotineLiBatch::compute`]. Allocates nothing after [`SlotineLiBatch::new`].
#[derive(Clone, Debug)]
pub struct SlotineLiBatch<const K: usize> {
    /// `phi_i` per body, entry `k` for all lanes.
    phi: Vec<[Lane<K>; 10]>,
    armature: Vec<Lane<K>>,
    poses: Poses<K>,
    v: Vec<BMotion<K>>,
    w: Vec<BMotion<K>>,
    alpha: Vec<BMotion<K>>,
    rho: Vec<BMotion<K>>,
    f: Vec<BForce<K>>,
    tau: Vec<Lane<K>>,
    /// `b_i` per body, entry `k` for all lanes.
    b: Vec<[Lane<K>; 10]>,
}

impl<const K: usize> SlotineLiBatch<K> {
    /// The workspace for `model`'s structure, every lane holding the
    /// parameters of `model`'s first lane.
    pub fn new(model: &BatchModel<K>) -> Self {
        let n = model.nv();
        let mut out = Self {
            phi: vec![[Lane::splat(0.0); 10]; n],
            armature: vec![Lane::splat(0.0); n],
            poses: Poses::new(n),
            v: vec![BMotion::default(); n],
            w: vec![BMotion::default(); n],
            alpha: vec![BMotion::default(); n],
            rho: vec![BMotion::default(); n],
            f: vec![BForce::default(); n],
            tau: vec![Lane::splat(0.0); n],
            b: vec![[Lane::splat(0.0); 10]; n],
        };
        for l in 0..K {
            out.set_lane(l, &model.structure);
        }
        out
    }

    /// Joints (and bodies) of the mechanism.
    pub fn nv(&self) -> usize {
        self.tau.len()
    }

    /// Takes `params`' link parameters `phi_i` and armatures `Ia_i` into
    /// lane `l` (only those: the structure stays the batch's; `params` must
    /// have as many bodies, which the callers ensure by building the batch
    /// from a model of the same structure).
    ///
    /// # Panics
    /// If `l >= K` or `params` has fewer bodies than the batch.
    #[inline]
    pub fn set_lane(&mut self, l: usize, params: &Model) {
        assert!(l < K, "lane {l} of a batch of {K}");
        for (i, (phi, ia)) in self.phi.iter_mut().zip(&mut self.armature).enumerate() {
            let p = params.link_params(i);
            for (k, x) in phi.iter_mut().enumerate() {
                x.0[l] = p[k];
            }
            ia.0[l] = params.armature(i);
        }
    }

    /// The torques of the last [`SlotineLiBatch::compute`], per joint.
    pub fn tau(&self) -> &[Lane<K>] {
        &self.tau
    }

    /// Body `i`'s block of `b = Y^T r` of the last
    /// [`SlotineLiBatch::compute`]: entry `k` is `b[10 i + k]` of the scalar
    /// layout.
    #[inline]
    pub fn b(&self, i: usize) -> &[Lane<K>; 10] {
        &self.b[i]
    }

    /// `tau = M(q) a + C(q, qd) v + g(q)` and `b = Y(q, qd, v, a)^T r` for
    /// every lane (lane `l` of each input is trial `l`), with each lane's
    /// parameters: [`crate::slotine_li_with_adjoint`] lane by lane, to
    /// rounding (see the module docs). O(n).
    ///
    /// # Errors
    /// [`DynamicsError::Dimension`] if an input does not have one lane
    /// vector per joint.
    pub fn compute(
        &mut self,
        model: &BatchModel<K>,
        q: &[Lane<K>],
        qd: &[Lane<K>],
        v: &[Lane<K>],
        a: &[Lane<K>],
        r: &[Lane<K>],
    ) -> Result<(), DynamicsError> {
        let n = self.nv();
        if model.nv() != n {
            return Err(DynamicsError::Dimension { what: "batch workspace", expected: model.nv(), got: n });
        }
        for (what, x) in [("q", q), ("qd", qd), ("v", v), ("a", a), ("r", r)] {
            if x.len() != n {
                return Err(DynamicsError::Dimension { what, expected: n, got: x.len() });
            }
        }
        super::dispatch::<K, _>(SlotineOp { model, work: self, q, qd, v, a, r });
        Ok(())
    }
}

struct SlotineOp<'a, const K: usize> {
    model: &'a BatchModel<K>,
    work: &'a mut SlotineLiBatch<K>,
    q: &'a [Lane<K>],
    qd: &'a [Lane<K>],
    v: &'a [Lane<K>],
    a: &'a [Lane<K>],
    r: &'a [Lane<K>],
}

impl<const K: usize> pulp::WithSimd for SlotineOp<'_, K> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        kernel(self.model, self.work, self.q, self.qd, self.v, self.a, self.r);
    }
}

/// `x + s e_k` on the angular part (`e_k` the joint's axis).
#[inline(always)]
fn add_axis<const K: usize>(m: BMotion<K>, k: usize, s: Lane<K>) -> BMotion<K> {
    BMotion { ang: m.ang.add_to(k, s), lin: m.lin }
}

/// The outward pass (velocities `v_i`, reference velocities `w_i`,
/// reference accelerations `alpha_i` with `alpha_0 = -g`, and the adjoint's
/// `rho_i`), each body's regressor factored once for `f_i = A_i phi_i` and
/// `b_i = A_i^T rho_i`, then the inward pass of the forces.
#[inline(always)]
fn kernel<const K: usize>(
    model: &BatchModel<K>,
    work: &mut SlotineLiBatch<K>,
    q: &[Lane<K>],
    qd: &[Lane<K>],
    v: &[Lane<K>],
    a: &[Lane<K>],
    r: &[Lane<K>],
) {
    let n = work.nv();
    work.poses.update(model, q);
    let a0 = base_acceleration::<K>(model.structure.gravity());
    // Every table cut to the `n` joints once, so that indexing one by a
    // joint `i < n` below needs no bounds check (as in ABA's kernel).
    let parent = &model.structure.parents()[..n];
    let rev = &model.revolute_axis[..n];
    let axial = &model.axial[..n];
    let subspaces = &model.subspaces[..n];
    let (qd, v, a, r) = (&qd[..n], &v[..n], &a[..n], &r[..n]);
    let SlotineLiBatch { phi, armature, poses, v: vel, w, alpha, rho, f, tau, b } = work;
    let (sc, xp) = poses.cut(n);
    let (phi, armature) = (&phi[..n], &armature[..n]);
    let (vel, w, alpha, rho) = (&mut vel[..n], &mut w[..n], &mut alpha[..n], &mut rho[..n]);
    let (f, tau, b) = (&mut f[..n], &mut tau[..n], &mut b[..n]);
    for i in 0..n {
        // Direct calls, not a closure: a closure called four times is left
        // out of line, compiled without the dispatched instruction set (its
        // fused multiply-adds became library calls, 6 % of a sweep).
        let (ax, sci, x) = (&axial[i], &sc[i], &xp[i]);
        let (vp, wp, ap, rp) = match parent[i] {
            Some(p) => (
                motion_in_child(ax, sci, x, &vel[p]),
                motion_in_child(ax, sci, x, &w[p]),
                motion_in_child(ax, sci, x, &alpha[p]),
                motion_in_child(ax, sci, x, &rho[p]),
            ),
            None => (BMotion::default(), BMotion::default(), motion_in_child(ax, sci, x, &a0), BMotion::default()),
        };
        let (vi, wi, ai, ri) = match rev[i] {
            Some((k, sign)) => {
                let sign = Lane::splat(sign);
                let vi = add_axis(vp, k, qd[i] * sign);
                let wj = v[i] * sign;
                // alpha_p + S a_i + v_i x S v_i, the cross product picked off e_k.
                let ai = BMotion {
                    ang: ap.ang.add_to(k, a[i] * sign) + cross_axis(&vi.ang, k, wj),
                    lin: ap.lin + cross_axis(&vi.lin, k, wj),
                };
                (vi, add_axis(wp, k, wj), ai, add_axis(rp, k, r[i] * sign))
            }
            None => {
                let s = &subspaces[i];
                let vi = vp.add(&s.scale(qd[i]));
                let wj = s.scale(v[i]);
                let ai = ap.add(&s.scale(a[i])).add(&vi.cross(&wj));
                (vi, wp.add(&wj), ai, rp.add(&s.scale(r[i])))
            }
        };
        vel[i] = vi;
        w[i] = wi;
        alpha[i] = ai;
        rho[i] = ri;
        let factor = Factor::new(&ai, &vi, &wi);
        f[i] = factor.apply(&phi[i]);
        b[i] = factor.transpose_apply(&ri);
    }
    for i in (0..n).rev() {
        let fi = f[i];
        let sf = match rev[i] {
            Some((k, sign)) => fi.ang.get(k) * Lane::splat(sign),
            None => subspaces[i].dot(&fi),
        };
        tau[i] = armature[i].mul_add(a[i], sf);
        if let Some(p) = parent[i] {
            let fp = force_in_parent(&axial[i], &sc[i], &xp[i], &fi);
            f[p] = f[p].add(&fp);
        }
    }
}

/// `nac_spatial::BodyRegressor` lane by lane: with `V = [omega; nu]`,
/// `w = [sigma; mu]`, `alpha = a_ang - omega x sigma / 2`,
/// `f_m = a_lin + sigma x nu`, `p = (omega sigma^T + sigma omega^T) / 2`,
/// `M^T = p - tr(p) 1 - [alpha]`, and the moments `n_k` of the six
/// rotational-inertia columns.
struct Factor<const K: usize> {
    mass: V3<K>,
    moment_t: M3<K>,
    rot: [V3<K>; 6],
}

impl<const K: usize> Factor<K> {
    #[inline(always)]
    fn new(a: &BMotion<K>, v: &BMotion<K>, w: &BMotion<K>) -> Self {
        let half = Lane::splat(0.5);
        let (om, nu, sg) = (&v.ang, &v.lin, &w.ang);
        let oxs = om.cross(sg);
        let al = V3 {
            x: (-half).mul_add(oxs.x, a.ang.x),
            y: (-half).mul_add(oxs.y, a.ang.y),
            z: (-half).mul_add(oxs.z, a.ang.z),
        };
        let mass = a.lin + sg.cross(nu);
        let (p00, p11, p22) = (om.x * sg.x, om.y * sg.y, om.z * sg.z);
        let p01 = half * om.x.mul_add(sg.y, om.y * sg.x);
        let p12 = half * om.y.mul_add(sg.z, om.z * sg.y);
        let p20 = half * om.z.mul_add(sg.x, om.x * sg.z);
        let d = p00 + p11 + p22;
        let moment_t = M3::from_rows([
            [p00 - d, p01 + al.z, p20 - al.y],
            [p01 - al.z, p11 - d, p12 + al.x],
            [p20 + al.y, p12 - al.x, p22 - d],
        ]);
        let rot = [
            V3 { x: al.x, y: p20, z: -p01 },
            V3 { x: -p12, y: al.y, z: p01 },
            V3 { x: p12, y: -p20, z: al.z },
            V3 { x: al.y - p20, y: al.x + p12, z: p00 - p11 },
            V3 { x: p11 - p22, y: al.z - p01, z: al.y + p20 },
            V3 { x: al.z + p01, y: p22 - p00, z: al.x - p12 },
        ];
        Self { mass, moment_t, rot }
    }

    /// `A phi = [h x f_m + sum_k n_k I_k; m f_m + M h]`.
    #[inline(always)]
    fn apply(&self, phi: &[Lane<K>; 10]) -> BForce<K> {
        let h = V3 { x: phi[1], y: phi[2], z: phi[3] };
        let mut ang = h.cross(&self.mass);
        for k in 0..6 {
            ang = self.rot[k].scale_add(phi[4 + k], &ang);
        }
        let lin = self.mass.scale_add(phi[0], &self.moment_t.tr_mul_vec(&h));
        BForce { ang, lin }
    }

    /// `A^T rho = [l . f_m, f_m x u + M^T l, (u . n_k)_k]` for `rho = [u; l]`.
    #[inline(always)]
    fn transpose_apply(&self, rho: &BMotion<K>) -> [Lane<K>; 10] {
        let (u, l) = (&rho.ang, &rho.lin);
        let h = self.mass.cross(u) + self.moment_t.mul_vec(l);
        let r = &self.rot;
        [
            l.dot(&self.mass),
            h.x,
            h.y,
            h.z,
            u.dot(&r[0]),
            u.dot(&r[1]),
            u.dot(&r[2]),
            u.dot(&r[3]),
            u.dot(&r[4]),
            u.dot(&r[5]),
        ]
    }
}
