//! `K` doubles side by side, one per trial, and the 3-vectors and 3x3
//! matrices made of them.
//!
//! Every operation is lane-wise: lane `l` of a result depends only on lane
//! `l` of the operands, through the same sequence of correctly rounded
//! IEEE-754 operations whatever `K` is. Products are accumulated with fused
//! multiply-adds ([`Lane::mul_add`]):
//!
//! - dot products (and `M v` row by row, `M^T v` column by column):
//!   `fma(a_2, b_2, fma(a_1, b_1, a_0 b_0))`;
//! - cross products: `(fma(a_y, b_z, -(a_z b_y)), ...)`.
//!
//! Under the kernel's AVX2+FMA dispatch a lane loop is a vector instruction;
//! on a machine without FMA, `f64::mul_add` is libm's `fma`, which rounds
//! the same way, so the bits are the same everywhere (only slower).

use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

/// `K` doubles, lane `l` belonging to trial `l` of a batch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lane<const K: usize>(pub [f64; K]);

impl<const K: usize> Default for Lane<K> {
    fn default() -> Self {
        Self::splat(0.0)
    }
}

impl<const K: usize> Lane<K> {
    /// Every lane `x`.
    #[inline(always)]
    pub const fn splat(x: f64) -> Self {
        Self([x; K])
    }

    /// `self * a + b` with one rounding per lane (a fused multiply-add: one
    /// instruction under the kernel's AVX2+FMA dispatch; elsewhere libm's
    /// `fma`, which is correctly rounded too, so the bits are the same on
    /// every machine).
    #[inline(always)]
    pub fn mul_add(self, a: Self, b: Self) -> Self {
        let mut out = self.0;
        for l in 0..K {
            out[l] = self.0[l].mul_add(a.0[l], b.0[l]);
        }
        Self(out)
    }

    /// Lane-wise map (for example a libm function, one lane at a time).
    #[inline(always)]
    pub fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let mut out = self.0;
        for x in &mut out {
            *x = f(*x);
        }
        Self(out)
    }
}

macro_rules! lane_binop {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const K: usize> $tr for Lane<K> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                let mut out = self.0;
                for l in 0..K {
                    out[l] = self.0[l] $op o.0[l];
                }
                Self(out)
            }
        }
    };
}
lane_binop!(Add, add, +);
lane_binop!(Sub, sub, -);
lane_binop!(Mul, mul, *);
lane_binop!(Div, div, /);

impl<const K: usize> Neg for Lane<K> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        let mut out = self.0;
        for x in &mut out {
            *x = -*x;
        }
        Self(out)
    }
}

impl<const K: usize> AddAssign for Lane<K> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

/// A 3-vector of lanes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct V3<const K: usize> {
    /// x component.
    pub x: Lane<K>,
    /// y component.
    pub y: Lane<K>,
    /// z component.
    pub z: Lane<K>,
}

impl<const K: usize> V3<K> {
    /// The same vector in every lane.
    #[inline(always)]
    pub fn splat(v: &nac_spatial::Vec3) -> Self {
        Self { x: Lane::splat(v.x), y: Lane::splat(v.y), z: Lane::splat(v.z) }
    }

    /// Writes lane `l` as an nalgebra vector.
    #[inline]
    pub fn lane(&self, l: usize) -> nac_spatial::Vec3 {
        nac_spatial::Vec3::new(self.x.0[l], self.y.0[l], self.z.0[l])
    }

    /// Sets lane `l`.
    #[inline]
    pub fn set_lane(&mut self, l: usize, v: &nac_spatial::Vec3) {
        self.x.0[l] = v.x;
        self.y.0[l] = v.y;
        self.z.0[l] = v.z;
    }

    /// The cross product, each component one fused multiply-add.
    #[inline(always)]
    pub fn cross(&self, b: &Self) -> Self {
        Self {
            x: self.y.mul_add(b.z, -(self.z * b.y)),
            y: self.z.mul_add(b.x, -(self.x * b.z)),
            z: self.x.mul_add(b.y, -(self.y * b.x)),
        }
    }

    /// The dot product `fma(z, z', fma(y, y', x x'))`.
    #[inline(always)]
    pub fn dot(&self, b: &Self) -> Lane<K> {
        self.z.mul_add(b.z, self.y.mul_add(b.y, self.x * b.x))
    }

    /// `v * s`, component-wise.
    #[inline(always)]
    pub fn scale(&self, s: Lane<K>) -> Self {
        Self { x: self.x * s, y: self.y * s, z: self.z * s }
    }

    /// Component `a` (0, 1, 2 for x, y, z).
    #[inline(always)]
    pub fn get(&self, a: usize) -> Lane<K> {
        match a {
            0 => self.x,
            1 => self.y,
            _ => self.z,
        }
    }

    /// The vector with `s` added to component `a`.
    #[inline(always)]
    pub fn add_to(mut self, a: usize, s: Lane<K>) -> Self {
        match a {
            0 => self.x += s,
            1 => self.y += s,
            _ => self.z += s,
        }
        self
    }

    /// `v * s + o`, component-wise, fused.
    #[inline(always)]
    pub fn scale_add(&self, s: Lane<K>, o: &Self) -> Self {
        Self { x: self.x.mul_add(s, o.x), y: self.y.mul_add(s, o.y), z: self.z.mul_add(s, o.z) }
    }
}

impl<const K: usize> Add for V3<K> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self { x: self.x + o.x, y: self.y + o.y, z: self.z + o.z }
    }
}

impl<const K: usize> Sub for V3<K> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self { x: self.x - o.x, y: self.y - o.y, z: self.z - o.z }
    }
}

impl<const K: usize> Neg for V3<K> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self { x: -self.x, y: -self.y, z: -self.z }
    }
}

/// A 3x3 matrix of lanes, `m[r][c]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct M3<const K: usize> {
    /// Entries, row-major.
    pub m: [[Lane<K>; 3]; 3],
}

impl<const K: usize> M3<K> {
    /// The same matrix in every lane.
    #[inline]
    pub fn splat(a: &nac_spatial::Mat3) -> Self {
        let mut m = [[Lane::splat(0.0); 3]; 3];
        for r in 0..3 {
            for c in 0..3 {
                m[r][c] = Lane::splat(a[(r, c)]);
            }
        }
        Self { m }
    }

    /// Lane `l` as an nalgebra matrix.
    pub fn lane(&self, l: usize) -> nac_spatial::Mat3 {
        nac_spatial::Mat3::from_fn(|r, c| self.m[r][c].0[l])
    }

    /// Sets lane `l`.
    #[inline]
    pub fn set_lane(&mut self, l: usize, a: &nac_spatial::Mat3) {
        for r in 0..3 {
            for c in 0..3 {
                self.m[r][c].0[l] = a[(r, c)];
            }
        }
    }

    /// From rows.
    #[inline(always)]
    pub fn from_rows(rows: [[Lane<K>; 3]; 3]) -> Self {
        Self { m: rows }
    }

    /// From columns.
    #[inline(always)]
    pub fn from_columns(c: [V3<K>; 3]) -> Self {
        Self { m: [[c[0].x, c[1].x, c[2].x], [c[0].y, c[1].y, c[2].y], [c[0].z, c[1].z, c[2].z]] }
    }

    /// Column `c`.
    #[inline(always)]
    pub fn column(&self, c: usize) -> V3<K> {
        V3 { x: self.m[0][c], y: self.m[1][c], z: self.m[2][c] }
    }

    /// Row `r`, as a vector.
    #[inline(always)]
    pub fn row(&self, r: usize) -> V3<K> {
        V3 { x: self.m[r][0], y: self.m[r][1], z: self.m[r][2] }
    }

    /// The transpose.
    #[inline(always)]
    pub fn transpose(&self) -> Self {
        let m = &self.m;
        Self { m: [[m[0][0], m[1][0], m[2][0]], [m[0][1], m[1][1], m[2][1]], [m[0][2], m[1][2], m[2][2]]] }
    }

    /// `M v`, a dot product per row.
    #[inline(always)]
    pub fn mul_vec(&self, v: &V3<K>) -> V3<K> {
        V3 { x: self.row(0).dot(v), y: self.row(1).dot(v), z: self.row(2).dot(v) }
    }

    /// `M^T v`, a dot product per column.
    #[inline(always)]
    pub fn tr_mul_vec(&self, v: &V3<K>) -> V3<K> {
        V3 { x: self.column(0).dot(v), y: self.column(1).dot(v), z: self.column(2).dot(v) }
    }

    /// `A B`, one `M v` per column of `B`.
    #[inline(always)]
    pub fn mul_mat(&self, b: &Self) -> Self {
        Self::from_columns([self.mul_vec(&b.column(0)), self.mul_vec(&b.column(1)), self.mul_vec(&b.column(2))])
    }

    /// The outer product `u v^T` (`u_r v_c`).
    #[inline(always)]
    pub fn outer(u: &V3<K>, v: &V3<K>) -> Self {
        Self {
            m: [
                [u.x * v.x, u.x * v.y, u.x * v.z],
                [u.y * v.x, u.y * v.y, u.y * v.z],
                [u.z * v.x, u.z * v.y, u.z * v.z],
            ],
        }
    }

    /// `M - u v^T`, each entry one fused multiply-add.
    #[inline(always)]
    pub fn sub_outer(&self, u: &V3<K>, v: &V3<K>) -> Self {
        let (u, v) = ([u.x, u.y, u.z], [v.x, v.y, v.z]);
        let mut m = self.m;
        for r in 0..3 {
            for c in 0..3 {
                m[r][c] = (-u[r]).mul_add(v[c], m[r][c]);
            }
        }
        Self { m }
    }

    /// `M * s`, entry-wise.
    #[inline(always)]
    pub fn scale(&self, s: Lane<K>) -> Self {
        let m = &self.m;
        Self {
            m: [
                [m[0][0] * s, m[0][1] * s, m[0][2] * s],
                [m[1][0] * s, m[1][1] * s, m[1][2] * s],
                [m[2][0] * s, m[2][1] * s, m[2][2] * s],
            ],
        }
    }
}

macro_rules! m3_entrywise {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const K: usize> $tr for M3<K> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                let (a, b) = (&self.m, &o.m);
                Self {
                    m: [
                        [a[0][0] $op b[0][0], a[0][1] $op b[0][1], a[0][2] $op b[0][2]],
                        [a[1][0] $op b[1][0], a[1][1] $op b[1][1], a[1][2] $op b[1][2]],
                        [a[2][0] $op b[2][0], a[2][1] $op b[2][1], a[2][2] $op b[2][2]],
                    ],
                }
            }
        }
    };
}
m3_entrywise!(Add, add, +);
m3_entrywise!(Sub, sub, -);

impl<const K: usize> AddAssign for M3<K> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}
