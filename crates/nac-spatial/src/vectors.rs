//! Spatial motion and force vectors and their cross products (RBDA sec. 2.9).

use crate::so3::skew;
use crate::{Mat6, Vec3, Vec6};
use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

/// A spatial motion vector `[omega; v]`: a velocity, acceleration or twist.
///
/// `omega` is the angular part, `v` the linear velocity of the body-fixed
/// point that coincides with the frame origin (RBDA sec. 2.2).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Motion {
    /// Angular part `omega`.
    pub ang: Vec3,
    /// Linear part `v`, at the frame origin.
    pub lin: Vec3,
}

/// A spatial force vector `[n; f]`: a wrench or a momentum.
///
/// `n` is the moment about the frame origin, `f` the resultant force.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Force {
    /// Moment part `n`, about the frame origin.
    pub ang: Vec3,
    /// Force part `f`.
    pub lin: Vec3,
}

macro_rules! spatial_vector_ops {
    ($t:ident) => {
        impl $t {
            /// Builds the vector from its angular and linear parts.
            #[inline]
            pub const fn new(ang: Vec3, lin: Vec3) -> Self {
                Self { ang, lin }
            }

            /// The zero vector.
            #[inline]
            pub fn zero() -> Self {
                Self { ang: Vec3::zeros(), lin: Vec3::zeros() }
            }

            /// The coordinates `[ang; lin]` as a 6-vector.
            #[inline]
            pub fn to_vector(&self) -> Vec6 {
                Vec6::new(self.ang.x, self.ang.y, self.ang.z, self.lin.x, self.lin.y, self.lin.z)
            }

            /// The vector with coordinates `[ang; lin] = v`.
            #[inline]
            pub fn from_vector(v: &Vec6) -> Self {
                Self { ang: Vec3::new(v[0], v[1], v[2]), lin: Vec3::new(v[3], v[4], v[5]) }
            }

            /// The Euclidean norm of the coordinates (frame- and unit-dependent;
            /// for tests and diagnostics).
            #[inline]
            pub fn coord_norm(&self) -> f64 {
                (self.ang.norm_squared() + self.lin.norm_squared()).sqrt()
            }
        }

        impl Add for $t {
            type Output = Self;
            #[inline]
            fn add(self, o: Self) -> Self {
                Self { ang: self.ang + o.ang, lin: self.lin + o.lin }
            }
        }

        impl Sub for $t {
            type Output = Self;
            #[inline]
            fn sub(self, o: Self) -> Self {
                Self { ang: self.ang - o.ang, lin: self.lin - o.lin }
            }
        }

        impl Neg for $t {
            type Output = Self;
            #[inline]
            fn neg(self) -> Self {
                Self { ang: -self.ang, lin: -self.lin }
            }
        }

        impl Mul<f64> for $t {
            type Output = Self;
            #[inline]
            fn mul(self, s: f64) -> Self {
                Self { ang: self.ang * s, lin: self.lin * s }
            }
        }

        impl AddAssign for $t {
            #[inline]
            fn add_assign(&mut self, o: Self) {
                self.ang += o.ang;
                self.lin += o.lin;
            }
        }

        impl SubAssign for $t {
            #[inline]
            fn sub_assign(&mut self, o: Self) {
                self.ang -= o.ang;
                self.lin -= o.lin;
            }
        }
    };
}

spatial_vector_ops!(Motion);
spatial_vector_ops!(Force);

impl Motion {
    /// The motion cross product `self x m` (Featherstone's `crm(self) m`):
    ///
    /// $$ \begin{bmatrix}\omega\\ v\end{bmatrix}\times\begin{bmatrix}\omega_m\\ v_m\end{bmatrix}
    ///    = \begin{bmatrix}\omega\times\omega_m\\ \omega\times v_m + v\times\omega_m\end{bmatrix} $$
    #[inline]
    pub fn cross(&self, m: &Motion) -> Motion {
        Motion { ang: self.ang.cross(&m.ang), lin: self.ang.cross(&m.lin) + self.lin.cross(&m.ang) }
    }

    /// The force cross product `self x* f` (Featherstone's `crf(self) f`):
    ///
    /// $$ \begin{bmatrix}\omega\\ v\end{bmatrix}\times^*\begin{bmatrix}n\\ f\end{bmatrix}
    ///    = \begin{bmatrix}\omega\times n + v\times f\\ \omega\times f\end{bmatrix} $$
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force { ang: self.ang.cross(&f.ang) + self.lin.cross(&f.lin), lin: self.ang.cross(&f.lin) }
    }

    /// The power pairing `m . f = omega . n + v . f`.
    #[inline]
    pub fn dot(&self, f: &Force) -> f64 {
        self.ang.dot(&f.ang) + self.lin.dot(&f.lin)
    }

    /// The 6x6 matrix `crm(self)` of `m -> self x m`.
    pub fn cross_matrix(&self) -> Mat6 {
        let w = skew(&self.ang);
        let v = skew(&self.lin);
        let mut out = Mat6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&w);
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&v);
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&w);
        out
    }

    /// The 6x6 matrix `crf(self) = -crm(self)^T` of `f -> self x* f`.
    pub fn cross_force_matrix(&self) -> Mat6 {
        -self.cross_matrix().transpose()
    }
}

impl Force {
    /// The power pairing `f . m = n . omega + f . v`.
    #[inline]
    pub fn dot(&self, m: &Motion) -> f64 {
        m.dot(self)
    }

    /// The 6x6 matrix of the linear map `w -> w x* self`, which is
    /// skew-symmetric (it appears in the body Coriolis factorisation).
    ///
    /// $$ w \times^* \begin{bmatrix}n\\ f\end{bmatrix}
    ///    = \begin{bmatrix} -\hat{n} & -\hat{f} \\ -\hat{f} & 0 \end{bmatrix} w $$
    pub fn cross_bar_matrix(&self) -> Mat6 {
        let n = skew(&self.ang);
        let f = skew(&self.lin);
        let mut out = Mat6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-n));
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-f));
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-f));
        out
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use proptest::prelude::*;

    pub(crate) fn vec3(range: f64) -> impl Strategy<Value = Vec3> {
        (-range..range, -range..range, -range..range).prop_map(|(x, y, z)| Vec3::new(x, y, z))
    }

    pub(crate) fn motion(range: f64) -> impl Strategy<Value = Motion> {
        (vec3(range), vec3(range)).prop_map(|(a, l)| Motion::new(a, l))
    }

    pub(crate) fn force(range: f64) -> impl Strategy<Value = Force> {
        (vec3(range), vec3(range)).prop_map(|(a, l)| Force::new(a, l))
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(6), ..ProptestConfig::default() })]

        #[test]
        fn cross_products_match_their_matrices(a in motion(5.0), b in motion(5.0), f in force(5.0)) {
            prop_assert!((a.cross(&b).to_vector() - a.cross_matrix() * b.to_vector()).norm() < 1e-12);
            prop_assert!((a.cross_force(&f).to_vector() - a.cross_force_matrix() * f.to_vector()).norm() < 1e-12);
            prop_assert!((b.cross_force(&f).to_vector() - f.cross_bar_matrix() * b.to_vector()).norm() < 1e-12);
            let bar = f.cross_bar_matrix();
            prop_assert!((bar + bar.transpose()).norm() < 1e-15);
        }

        #[test]
        fn duality_of_cross_products(a in motion(5.0), b in motion(5.0), f in force(5.0)) {
            // (a x b) . f = - b . (a x* f)  (RBDA eq. 2.34)
            prop_assert!(((a.cross(&b)).dot(&f) + b.dot(&a.cross_force(&f))).abs() < 1e-10);
            // a x a = 0
            prop_assert!(a.cross(&a).coord_norm() < 1e-12);
        }

        #[test]
        fn jacobi_identity(a in motion(3.0), b in motion(3.0), c in motion(3.0)) {
            let s = a.cross(&b.cross(&c)) + b.cross(&c.cross(&a)) + c.cross(&a.cross(&b));
            prop_assert!(s.coord_norm() < 1e-10);
        }

        #[test]
        fn vector_round_trip(a in motion(5.0), f in force(5.0)) {
            prop_assert_eq!(Motion::from_vector(&a.to_vector()), a);
            prop_assert_eq!(Force::from_vector(&f.to_vector()), f);
            prop_assert!(((a + a * 2.0 - a) - a * 2.0).coord_norm() < 1e-12);
            prop_assert!(((-f) + f).coord_norm() == 0.0);
        }
    }
}
