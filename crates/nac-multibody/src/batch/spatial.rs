//! Spatial vectors, transforms and inertias of `K` trials at once: the
//! lane-wise counterparts of `nac-spatial`'s `Motion`, `Force`, `Se3`,
//! `Inertia` and `ArticulatedInertia` operations that the articulated-body
//! algorithm uses (the same formulas, named after the scalar methods;
//! the articulated inertia keeps its `A` and `C` blocks symmetric).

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

/// `K` symmetric 3x3 matrices, six entries each.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct BSym<const K: usize> {
    pub(crate) xx: Lane<K>,
    pub(crate) yy: Lane<K>,
    pub(crate) zz: Lane<K>,
    pub(crate) xy: Lane<K>,
    pub(crate) yz: Lane<K>,
    pub(crate) zx: Lane<K>,
}

impl<const K: usize> BSym<K> {
    /// Writes entries (0,0), (1,1), (2,2), (0,1), (1,2), (2,0) of `m` (a
    /// symmetric matrix) into lane `l`.
    fn set_lane(&mut self, l: usize, m: &nac_spatial::Mat3) {
        self.xx.0[l] = m[(0, 0)];
        self.yy.0[l] = m[(1, 1)];
        self.zz.0[l] = m[(2, 2)];
        self.xy.0[l] = m[(0, 1)];
        self.yz.0[l] = m[(1, 2)];
        self.zx.0[l] = m[(2, 0)];
    }

    /// The full matrix, rows of columns.
    #[inline(always)]
    pub(crate) fn full(&self) -> [[Lane<K>; 3]; 3] {
        [[self.xx, self.xy, self.zx], [self.xy, self.yy, self.yz], [self.zx, self.yz, self.zz]]
    }

    /// The symmetric matrix of entries (0,0), (1,1), (2,2), (0,1), (1,2),
    /// (2,0) of `m`.
    #[inline(always)]
    pub(crate) fn from_full(m: &[[Lane<K>; 3]; 3]) -> Self {
        Self { xx: m[0][0], yy: m[1][1], zz: m[2][2], xy: m[0][1], yz: m[1][2], zx: m[2][0] }
    }

    /// Column `c` (equal to row `c`).
    #[inline(always)]
    pub(crate) fn column(&self, c: usize) -> V3<K> {
        match c {
            0 => V3 { x: self.xx, y: self.xy, z: self.zx },
            1 => V3 { x: self.xy, y: self.yy, z: self.yz },
            _ => V3 { x: self.zx, y: self.yz, z: self.zz },
        }
    }

    /// Diagonal entry `c`.
    #[inline(always)]
    pub(crate) fn diagonal(&self, c: usize) -> Lane<K> {
        match c {
            0 => self.xx,
            1 => self.yy,
            _ => self.zz,
        }
    }

    /// `S v`.
    #[inline(always)]
    pub(crate) fn mul_vec(&self, v: &V3<K>) -> V3<K> {
        V3 { x: self.column(0).dot(v), y: self.column(1).dot(v), z: self.column(2).dot(v) }
    }

    /// `S - w u^T` for `w` parallel to `u` (so that the result is symmetric),
    /// each entry one fused multiply-add.
    #[inline(always)]
    pub(crate) fn sub_outer(&self, w: &V3<K>, u: &V3<K>) -> Self {
        Self {
            xx: (-w.x).mul_add(u.x, self.xx),
            yy: (-w.y).mul_add(u.y, self.yy),
            zz: (-w.z).mul_add(u.z, self.zz),
            xy: (-w.x).mul_add(u.y, self.xy),
            yz: (-w.y).mul_add(u.z, self.yz),
            zx: (-w.z).mul_add(u.x, self.zx),
        }
    }

    /// `R S R^T`: `P = R S`, then the six entries `(P R^T)_ab`.
    #[inline(always)]
    pub(crate) fn rotated(&self, r: &M3<K>) -> Self {
        // (No closures here: a closure is not forced inline, and outside the
        // kernel's AVX2+FMA context every fused multiply-add is a libm call.)
        let (r0, r1, r2) = (r.row(0), r.row(1), r.row(2));
        let (p0, p1, p2) = (self.mul_vec(&r0), self.mul_vec(&r1), self.mul_vec(&r2));
        Self { xx: p0.dot(&r0), yy: p1.dot(&r1), zz: p2.dot(&r2), xy: p0.dot(&r1), yz: p1.dot(&r2), zx: p2.dot(&r0) }
    }

    /// `self + o`.
    #[inline(always)]
    pub(crate) fn add(&self, o: &Self) -> Self {
        Self {
            xx: self.xx + o.xx,
            yy: self.yy + o.yy,
            zz: self.zz + o.zz,
            xy: self.xy + o.xy,
            yz: self.yz + o.yz,
            zx: self.zx + o.zx,
        }
    }
}

/// `K` articulated-body inertias `[[A, B], [B^T, C]]`, with `A` and `C`
/// stored as symmetric matrices (21 numbers per lane instead of 27).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct BArticulated<const K: usize> {
    pub(crate) a: BSym<K>,
    pub(crate) b: M3<K>,
    pub(crate) c: BSym<K>,
}

impl<const K: usize> BArticulated<K> {
    /// Writes `ArticulatedInertia::from(inertia)` into lane `l`: `A = bar I`,
    /// `B = [h]`, `C = 1 m`.
    pub(crate) fn set_lane_rigid(&mut self, l: usize, inertia: &Inertia) {
        let ai = nac_spatial::ArticulatedInertia::from(inertia);
        self.a.set_lane(l, &ai.a);
        self.b.set_lane(l, &ai.b);
        self.c.set_lane(l, &ai.c);
    }

    /// `[A w + B v; B^T w + C v]`.
    #[inline(always)]
    pub(crate) fn apply(&self, m: &BMotion<K>) -> BForce<K> {
        BForce {
            ang: self.a.mul_vec(&m.ang) + self.b.mul_vec(&m.lin),
            lin: self.b.tr_mul_vec(&m.ang) + self.c.mul_vec(&m.lin),
        }
    }

    /// [`BArticulated::apply`] to a motion whose `z` components are zero
    /// (read as zero whatever they hold): the same dot products without
    /// their last term, which adds an exact zero to a finite sum.
    #[inline(always)]
    pub(crate) fn apply_planar(&self, m: &BMotion<K>) -> BForce<K> {
        // (A function, not a closure: see `BSym::rotated`.)
        let (w, v) = (&m.ang, &m.lin);
        let (a, b, c) = (&self.a, &self.b, &self.c);
        BForce {
            ang: V3 {
                x: dot2(a.column(0), w) + dot2(b.row(0), v),
                y: dot2(a.column(1), w) + dot2(b.row(1), v),
                z: dot2(a.column(2), w) + dot2(b.row(2), v),
            },
            lin: V3 {
                x: dot2(b.column(0), w) + dot2(c.column(0), v),
                y: dot2(b.column(1), w) + dot2(c.column(1), v),
                z: dot2(b.column(2), w) + dot2(c.column(2), v),
            },
        }
    }

    /// `I - u u^T / d` (the articulated inertia passed to the parent),
    /// given `inv = 1 / d`.
    #[inline(always)]
    pub(crate) fn sub_outer(&self, u: &BForce<K>, inv: Lane<K>) -> Self {
        let (un, uf) = (&u.ang, &u.lin);
        let (wn, wf) = (un.scale(inv), uf.scale(inv));
        Self { a: self.a.sub_outer(&wn, un), b: self.b.sub_outer(&wn, uf), c: self.c.sub_outer(&wf, uf) }
    }

    /// `X^* I X^-1` for the pose `x = (R, t)` of this body's frame in its
    /// parent's: the blocks rotated, `a = R A R^T`, `b = R B R^T`,
    /// `c = R C R^T`, then [`BArticulated::translated`] by `t`.
    #[inline(always)]
    pub(crate) fn transformed(&self, x: &BSe3<K>) -> Self {
        let r = &x.rot;
        let a = self.a.rotated(r);
        let c = self.c.rotated(r);
        let b = r.mul_mat(&self.b).mul_mat(&r.transpose());
        Self { a, b, c }.translated(&x.trans)
    }

    /// `X^* I X^-1` for a pure translation by `t`: with `[t]` the
    /// cross-product matrix, `A' = A + [t] B^T + B [t]^T + [t] C [t]^T`,
    /// `B' = B + [t] C`, `C' = C`.
    #[inline(always)]
    pub(crate) fn translated(&self, t: &V3<K>) -> Self {
        let (tc, tct) = translation_of_c(t, &self.c);
        let tb = translation_of_b(t, &self.b);
        Self { a: translated_a(&self.a, &tb, &tct), b: self.b + tc, c: self.c }
    }

    /// `self + o`, block by block.
    #[inline(always)]
    pub(crate) fn add(&self, o: &Self) -> Self {
        Self { a: self.a.add(&o.a), b: self.b + o.b, c: self.c.add(&o.c) }
    }
}

/// `r . x` for an `x` whose `z` is zero: `fma(r_y, x_y, r_x x_x)`, the
/// first two steps of [`V3::dot`].
#[inline(always)]
fn dot2<const K: usize>(r: V3<K>, x: &V3<K>) -> Lane<K> {
    r.y.mul_add(x.y, r.x * x.x)
}

/// The terms of [`BArticulated::translated`] that come from `C`: `[t] C`,
/// column by column, and the rows of `[t] C [t]^T` (row `k` is
/// `t x (row k of [t] C)`).
#[inline(always)]
pub(crate) fn translation_of_c<const K: usize>(t: &V3<K>, c: &BSym<K>) -> (M3<K>, [V3<K>; 3]) {
    let tc = M3::from_columns([t.cross(&c.column(0)), t.cross(&c.column(1)), t.cross(&c.column(2))]);
    let tct = [t.cross(&tc.row(0)), t.cross(&tc.row(1)), t.cross(&tc.row(2))];
    (tc, tct)
}

/// The columns of `[t] B^T` (column `k` is `t x (row k of B)`), for
/// [`BArticulated::translated`].
#[inline(always)]
pub(crate) fn translation_of_b<const K: usize>(t: &V3<K>, b: &M3<K>) -> [V3<K>; 3] {
    [t.cross(&b.row(0)), t.cross(&b.row(1)), t.cross(&b.row(2))]
}

/// `A + [t] B^T + B [t]^T + [t] C [t]^T` from the columns `tb` of `[t] B^T`
/// and the rows `tct` of `[t] C [t]^T`.
#[inline(always)]
pub(crate) fn translated_a<const K: usize>(a: &BSym<K>, tb: &[V3<K>; 3], tct: &[V3<K>; 3]) -> BSym<K> {
    let [r0, r1, r2] = tct;
    BSym {
        xx: a.xx + (tb[0].x + tb[0].x) + r0.x,
        yy: a.yy + (tb[1].y + tb[1].y) + r1.y,
        zz: a.zz + (tb[2].z + tb[2].z) + r2.z,
        xy: a.xy + (tb[1].x + tb[0].y) + r0.y,
        yz: a.yz + (tb[2].y + tb[1].z) + r1.z,
        zx: a.zx + (tb[0].z + tb[2].x) + r2.x,
    }
}

/// The base acceleration `[0; -g]` in every lane.
#[inline(always)]
pub(crate) fn base_acceleration<const K: usize>(g: &Vec3) -> BMotion<K> {
    BMotion { ang: V3::splat(&Vec3::zeros()), lin: V3::splat(&(-g)) }
}
