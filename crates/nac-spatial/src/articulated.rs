//! Articulated-body inertia: a general symmetric 6x6 inertia operator kept as
//! three 3x3 blocks (RBDA sec. 7.2), for the articulated-body algorithm.

use crate::so3::{rotate_symmetric, skew};
use crate::{Force, Inertia, Mat3, Mat6, Motion, Se3};

/// A symmetric 6x6 inertia operator on motion vectors,
///
/// $$ \mathcal I^A = \begin{bmatrix} A & B \\ B^T & C \end{bmatrix},
///    \qquad A = A^T,\ C = C^T, $$
///
/// the form articulated-body inertias take (they are not rigid-body inertias:
/// `C` need not be a multiple of the identity). Operations work on the blocks
/// so that the 6x6 congruence of a frame change costs a few 3x3 products.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArticulatedInertia {
    /// Angular-angular block `A`.
    pub a: Mat3,
    /// Angular-linear block `B`.
    pub b: Mat3,
    /// Linear-linear block `C`.
    pub c: Mat3,
}

impl Default for ArticulatedInertia {
    fn default() -> Self {
        Self::zero()
    }
}

impl From<&Inertia> for ArticulatedInertia {
    fn from(i: &Inertia) -> Self {
        Self { a: i.rot, b: skew(&i.h), c: Mat3::identity() * i.mass }
    }
}

impl ArticulatedInertia {
    /// The zero operator.
    #[inline]
    pub fn zero() -> Self {
        Self { a: Mat3::zeros(), b: Mat3::zeros(), c: Mat3::zeros() }
    }

    /// `I m` for a motion vector `m = [omega; v]`.
    #[inline]
    pub fn apply(&self, m: &Motion) -> Force {
        Force { ang: self.a * m.ang + self.b * m.lin, lin: self.b.tr_mul(&m.ang) + self.c * m.lin }
    }

    /// The 6x6 matrix.
    pub fn matrix(&self) -> Mat6 {
        let mut out = Mat6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.a);
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&self.b);
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&self.b.transpose());
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.c);
        out
    }

    /// `self - u u^T / d`, the rank-one update of the articulated-body
    /// algorithm (RBDA eq. 7.38), for a force vector `u`.
    #[inline]
    pub fn sub_outer(&self, u: &Force, d: f64) -> Self {
        let inv = 1.0 / d;
        let (un, uf) = (&u.ang, &u.lin);
        Self {
            a: self.a - un * un.transpose() * inv,
            b: self.b - un * uf.transpose() * inv,
            c: self.c - uf * uf.transpose() * inv,
        }
    }

    /// The operator expressed in frame A, given it in frame B and the pose
    /// `x` of B in A: `X^* I X^-1` with `X = ^A X_B`. After rotating each
    /// block (`R A R^T`, ...), the translation `t` acts as
    ///
    /// $$ A \leftarrow A + \hat t B^T - B \hat t - \hat t C \hat t,\quad
    ///    B \leftarrow B + \hat t C,\quad C \leftarrow C. $$
    ///
    /// The products with `[t]` are taken as cross products (`[t] C` column by
    /// column, `[t] B^T` on the rows of `B`, `-[t] C [t]` row by row from
    /// `[t] C`, using `B [t] = -([t] B^T)^T`), and the blocks `A` and `C`,
    /// symmetric as the type requires, are rotated through six entries each,
    /// so they stay exactly symmetric.
    #[inline]
    pub fn transformed(&self, x: &Se3) -> Self {
        let r = &x.rot;
        let t = &x.trans;
        let a = rotate_symmetric(r, &self.a);
        let b = r * self.b * r.transpose();
        let c = rotate_symmetric(r, &self.c);
        let tc = Mat3::from_columns(&[t.cross(&c.column(0)), t.cross(&c.column(1)), t.cross(&c.column(2))]);
        let tbt = Mat3::from_columns(&[
            t.cross(&b.row(0).transpose()),
            t.cross(&b.row(1).transpose()),
            t.cross(&b.row(2).transpose()),
        ]);
        // -[t] C [t] = -([t] C) [t]; row i is t x (row i of [t] C). Symmetric.
        let r0 = t.cross(&tc.row(0).transpose());
        let r1 = t.cross(&tc.row(1).transpose());
        let r2 = t.cross(&tc.row(2).transpose());
        #[rustfmt::skip]
        let tct = Mat3::new(
            r0.x, r0.y, r0.z,
            r0.y, r1.y, r1.z,
            r0.z, r1.z, r2.z,
        );
        Self { a: a + tbt + tbt.transpose() + tct, b: b + tc, c }
    }

    /// Symmetrises the diagonal blocks (to stop rounding drift).
    #[inline]
    pub fn symmetrized(&self) -> Self {
        Self { a: (self.a + self.a.transpose()) * 0.5, b: self.b, c: (self.c + self.c.transpose()) * 0.5 }
    }
}

impl std::ops::AddAssign for ArticulatedInertia {
    #[inline]
    fn add_assign(&mut self, o: Self) {
        self.a += o.a;
        self.b += o.b;
        self.c += o.c;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inertia::tests::inertia;
    use crate::se3::tests::se3;
    use crate::vectors::tests::{force, motion};
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(8), ..ProptestConfig::default() })]

        #[test]
        fn matches_rigid_inertia(i in inertia(), m in motion(3.0)) {
            let ai = ArticulatedInertia::from(&i);
            prop_assert!((ai.matrix() - i.matrix()).norm() < 1e-15);
            prop_assert!((ai.apply(&m) - i * m).coord_norm() < 1e-12);
        }

        #[test]
        fn transformed_is_congruence(i in inertia(), j in inertia(), u in force(1.0), x in se3()) {
            // A general (non-rigid) symmetric operator: rigid minus a rank-one term, plus another body.
            let mut ai = ArticulatedInertia::from(&i).sub_outer(&u, 50.0);
            ai += ArticulatedInertia::from(&j);
            let xm = x.to_motion_matrix();
            let expected = x.to_force_matrix() * ai.matrix() * xm.try_inverse().unwrap();
            prop_assert!((ai.transformed(&x).matrix() - expected).norm() < 1e-9 * (1.0 + expected.norm()));
            let m = ai.transformed(&x).matrix();
            prop_assert!((m - m.transpose()).norm() < 1e-10 * (1.0 + m.norm()));
        }

        #[test]
        fn rank_one_update(i in inertia(), u in force(1.0), d in 0.5..5.0f64, m in motion(2.0)) {
            let ai = ArticulatedInertia::from(&i).sub_outer(&u, d);
            let uv = u.to_vector();
            let expected = i.matrix() - uv * uv.transpose() / d;
            prop_assert!((ai.matrix() - expected).norm() < 1e-12 * (1.0 + expected.norm()));
            prop_assert!((ai.apply(&m).to_vector() - expected * m.to_vector()).norm() < 1e-10);
            prop_assert!((ai.symmetrized().matrix() - ai.matrix()).norm() < 1e-15);
        }
    }
}
