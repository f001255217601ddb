//! Spatial vectors, transforms and inertias of `K` trials at once: the
//! lane-wise images of `nac-spatial`'s `Motion`, `Force`, `Se3`, `Inertia`
//! and `ArticulatedInertia` operations that the articulated-body algorithm
//! uses, each written to perform the scalar method's operations in its
//! order (the scalar source is quoted in each doc comment).

use super::lane::{Lane, M3, V3};
use nac_spatial::{Inertia, Motion, Vec3};

/// `K` motion vectors `[omega; v]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct BMotion<const K: usize> {
    pub(crate) ang: V3<K>,
    pub(crate) lin: V3<K>,
}

/// `K` force vectors `[n; f]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct BForce<const K: usize> {
    pub(crate) ang: V3<K>,
    pub(crate) lin: V3<K>,
}

impl<const K: usize> BMotion<K> {
    #[inline(always)]
    pub(crate) fn splat(m: &Motion) -> Self {
        Self { ang: V3::splat(&m.ang), lin: V3::splat(&m.lin) }
    }

    /// `m + o`.
    #[inline(always)]
    pub(crate) fn add(&self, o: &Self) -> Self {
        Self { ang: self.ang + o.ang, lin: self.lin + o.lin }
    }

    /// `m * s` (`ang * s`, `lin * s`).
    #[inline(always)]
    pub(crate) fn scale(&self, s: Lane<K>) -> Self {
        Self { ang: self.ang.scale(s), lin: self.lin.scale(s) }
    }

    /// `Motion::cross`: `[w x w_m; w x v_m + v x w_m]`.
    #[inline(always)]
    pub(crate) fn cross(&self, m: &Self) -> Self {
        Self { ang: self.ang.cross(&m.ang), lin: self.ang.cross(&m.lin) + self.lin.cross(&m.ang) }
    }

    /// `Motion::cross_force`: `[w x n + v x f; w x f]`.
    #[inline(always)]
    pub(crate) fn cross_force(&self, f: &BForce<K>) -> BForce<K> {
        BForce { ang: self.ang.cross(&f.ang) + self.lin.cross(&f.lin), lin: self.ang.cross(&f.lin) }
    }

    /// `Motion::dot`: `w . n + v . f`.
    #[inline(always)]
    pub(crate) fn dot(&self, f: &BForce<K>) -> Lane<K> {
        self.ang.dot(&f.ang) + self.lin.dot(&f.lin)
    }
}

impl<const K: usize> BForce<K> {
    /// `f + o`.
    #[inline(always)]
    pub(crate) fn add(&self, o: &Self) -> Self {
        Self { ang: self.ang + o.ang, lin: self.lin + o.lin }
    }

    /// `f * s`.
    #[inline(always)]
    pub(crate) fn scale(&self, s: Lane<K>) -> Self {
        Self { ang: self.ang.scale(s), lin: self.lin.scale(s) }
    }
}

/// `K` rigid transforms `(R, t)`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct BSe3<const K: usize> {
    pub(crate) rot: M3<K>,
    pub(crate) trans: V3<K>,
}

impl<const K: usize> BSe3<K> {
    /// `Se3::inv_act_motion`: `[R^T w; R^T (v - t x w)]`.
    #[inline(always)]
    pub(crate) fn inv_act_motion(&self, m: &BMotion<K>) -> BMotion<K> {
        BMotion { ang: self.rot.tr_mul_vec(&m.ang), lin: self.rot.tr_mul_vec(&(m.lin - self.trans.cross(&m.ang))) }
    }

    /// `Se3::act_force`: `f_A = R f`, `n_A = R n + t x f_A`.
    #[inline(always)]
    pub(crate) fn act_force(&self, f: &BForce<K>) -> BForce<K> {
        let lin = self.rot.mul_vec(&f.lin);
        BForce { ang: self.rot.mul_vec(&f.ang) + self.trans.cross(&lin), lin }
    }
}

/// `K` rigid-body inertias `(m, h, bar I)`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct BInertia<const K: usize> {
    pub(crate) mass: Lane<K>,
    pub(crate) h: V3<K>,
    pub(crate) rot: M3<K>,
}

impl<const K: usize> BInertia<K> {
    /// Writes `inertia` into lane `l`.
    pub(crate) fn set_lane(&mut self, l: usize, inertia: &Inertia) {
        self.mass.0[l] = inertia.mass;
        self.h.set_lane(l, &inertia.h);
        self.rot.set_lane(l, &inertia.rot);
    }

    /// `Inertia::apply`: `[bar I w + h x v; v m - h x w]`.
    #[inline(always)]
    pub(crate) fn apply(&self, m: &BMotion<K>) -> BForce<K> {
        BForce {
            ang: self.rot.mul_vec(&m.ang) + self.h.cross(&m.lin),
            lin: m.lin.scale(self.mass) - self.h.cross(&m.ang),
        }
    }
}

/// `K` articulated-body inertias `[[A, B], [B^T, C]]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct BArticulated<const K: usize> {
    pub(crate) a: M3<K>,
    pub(crate) b: M3<K>,
    pub(crate) c: M3<K>,
}

impl<const K: usize> BArticulated<K> {
    /// Writes `ArticulatedInertia::from(inertia)` into lane `l`: `A = bar I`,
    /// `B = [h]`, `C = 1 m` (with the products `0 m` of the identity's zeros,
    /// so that even the signs of zeros match).
    pub(crate) fn set_lane_rigid(&mut self, l: usize, inertia: &Inertia) {
        let ai = nac_spatial::ArticulatedInertia::from(inertia);
        self.a.set_lane(l, &ai.a);
        self.b.set_lane(l, &ai.b);
        self.c.set_lane(l, &ai.c);
    }

    /// `ArticulatedInertia::apply`: `[A w + B v; B^T w + C v]`.
    #[inline(always)]
    pub(crate) fn apply(&self, m: &BMotion<K>) -> BForce<K> {
        BForce {
            ang: self.a.mul_vec(&m.ang) + self.b.mul_vec(&m.lin),
            lin: self.b.tr_mul_vec(&m.ang) + self.c.mul_vec(&m.lin),
        }
    }

    /// `ArticulatedInertia::sub_outer`: `inv = 1 / d`, `A - (n n^T) inv`,
    /// `B - (n f^T) inv`, `C - (f f^T) inv`.
    #[inline(always)]
    pub(crate) fn sub_outer(&self, u: &BForce<K>, d: Lane<K>) -> Self {
        let inv = Lane::splat(1.0) / d;
        let (un, uf) = (&u.ang, &u.lin);
        Self {
            a: self.a - M3::outer(un, un).scale(inv),
            b: self.b - M3::outer(un, uf).scale(inv),
            c: self.c - M3::outer(uf, uf).scale(inv),
        }
    }

    /// `ArticulatedInertia::transformed`: the blocks rotated (`A` and `C`
    /// through `rotate_symmetric`, `B` as `(R B) R^T`), then the translation
    /// applied through cross products, in the scalar method's order.
    #[inline(always)]
    pub(crate) fn transformed(&self, x: &BSe3<K>) -> Self {
        let r = &x.rot;
        let t = &x.trans;
        let a = rotate_symmetric(r, &self.a);
        let b = r.mul_mat(&self.b).mul_mat(&r.transpose());
        let c = rotate_symmetric(r, &self.c);
        let tc = M3::from_columns([t.cross(&c.column(0)), t.cross(&c.column(1)), t.cross(&c.column(2))]);
        let tbt = M3::from_columns([t.cross(&b.row(0)), t.cross(&b.row(1)), t.cross(&b.row(2))]);
        let r0 = t.cross(&tc.row(0));
        let r1 = t.cross(&tc.row(1));
        let r2 = t.cross(&tc.row(2));
        let tct = M3::from_rows([[r0.x, r0.y, r0.z], [r0.y, r1.y, r1.z], [r0.z, r1.z, r2.z]]);
        Self { a: a + tbt + tbt.transpose() + tct, b: b + tc, c }
    }

    /// `+=` block by block.
    #[inline(always)]
    pub(crate) fn add_assign(&mut self, o: &Self) {
        self.a += o.a;
        self.b += o.b;
        self.c += o.c;
    }
}

/// `nac_spatial`'s `rotate_symmetric`: `P = R S`, then the six entries
/// `(P R^T)_ab = (P_a0 R_b0 + P_a1 R_b1) + P_a2 R_b2`, mirrored.
#[inline(always)]
fn rotate_symmetric<const K: usize>(r: &M3<K>, s: &M3<K>) -> M3<K> {
    let p = r.mul_mat(s);
    let (p, r) = (&p.m, &r.m);
    macro_rules! e {
        ($a:expr, $b:expr) => {
            p[$a][0] * r[$b][0] + p[$a][1] * r[$b][1] + p[$a][2] * r[$b][2]
        };
    }
    let (xx, yy, zz, xy, yz, zx) = (e!(0, 0), e!(1, 1), e!(2, 2), e!(0, 1), e!(1, 2), e!(2, 0));
    M3::from_rows([[xx, xy, zx], [xy, yy, yz], [zx, yz, zz]])
}

/// The base acceleration `[0; -g]` in every lane.
#[inline(always)]
pub(crate) fn base_acceleration<const K: usize>(g: &Vec3) -> BMotion<K> {
    BMotion { ang: V3::splat(&Vec3::zeros()), lin: V3::splat(&(-g)) }
}
