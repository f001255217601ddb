//! Discrete-time steps of the natural adaptation law (paper eq. 27),
//!
//! $$ \dot P = -\tfrac{1}{\gamma}\,P B P, \qquad B = f^*(b), $$
//!
//! over one control period `dt` with `B` held constant, written with
//! `h = dt / gamma`. Three steps are offered side by side:
//!
//! | step | formula | stays positive-definite? |
//! |---|---|---|
//! | [`euler_step`] (the paper's) | `P - h P B P` | no: leaves the cone once `h lambda_max(P^1/2 B P^1/2) >= 1` |
//! | [`exact_inverse_step`] | `(P^-1 + h B)^-1` | only while `P^-1 + h B` is positive-definite; otherwise an error |
//! | [`retraction_step`] | `P^1/2 expm(-h P^1/2 B P^1/2) P^1/2` | always (for finite `h B`) |
//!
//! Eq. 27 is linear in `P^-1`: `d(P^-1)/dt = B / gamma`, so with `B` held
//! over the period the exact solution is `P^-1 + h B`; when that matrix
//! loses definiteness the continuous law itself blows up within the period.
//! The retraction is the Riemannian exponential map of the affine-invariant
//! metric applied to the natural-gradient velocity `-h P B P`: a geodesic
//! step. All three agree to first order in `h`.

use crate::columns::{Columns, column4, mul_columns, product, product4};
use crate::spd4::{Cholesky4, expm4_in};
use crate::{Mat4, SpdError};

/// Which discrete step of the natural law to take.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum NaturalStep {
    /// Explicit Euler, `P - h P B P` (the paper's choice, sec. V).
    Euler,
    /// The exact zero-order-hold step in `P^-1`, `(P^-1 + h B)^-1`.
    ExactInverse,
    /// The exponential retraction (geodesic step).
    Retraction,
}

impl NaturalStep {
    /// All variants, in a fixed order.
    pub const ALL: [NaturalStep; 3] = [NaturalStep::Euler, NaturalStep::ExactInverse, NaturalStep::Retraction];

    /// A short lowercase name (`euler`, `exact-inverse`, `retraction`).
    pub fn name(self) -> &'static str {
        match self {
            NaturalStep::Euler => "euler",
            NaturalStep::ExactInverse => "exact-inverse",
            NaturalStep::Retraction => "retraction",
        }
    }

    /// Takes this step from `p` with `B = b` and `h = dt / gamma`.
    ///
    /// # Errors
    /// See [`exact_inverse_step`] and [`retraction_step`]; the Euler step
    /// never fails (and may leave the cone).
    #[inline]
    pub fn apply(self, p: &Mat4, b: &Mat4, h: f64) -> Result<Mat4, SpdError> {
        match self {
            NaturalStep::Euler => Ok(euler_step(p, b, h)),
            NaturalStep::ExactInverse => exact_inverse_step(p, b, h),
            NaturalStep::Retraction => retraction_step(p, b, h),
        }
    }
}

/// `(m + m^T) / 2`.
#[inline]
pub fn symmetrize(m: &Mat4) -> Mat4 {
    (m + m.transpose()) * 0.5
}

/// Runs `op` under AVX2+FMA (x86-64-v3) where the CPU has it, else in the
/// baseline: four-wide vectors, which fit a 4x4 column. Not AVX-512, under
/// which the four-wide paths here would fall back to one number at a time.
/// The dispatch of [`euler_step`], [`congruence`], the adaptation laws' loop
/// over links in `nac-control`, and the narrow batches of
/// `nac_multibody::batch`; `op`'s body should be `#[inline(always)]` for the
/// instruction set to reach it. The instruction set never changes a result
/// here (Rust does not fuse a multiply and an add on its own).
#[inline(always)]
pub fn dispatch_four_wide<Op: pulp::WithSimd>(op: Op) -> Op::Output {
    #[cfg(target_arch = "x86_64")]
    return match pulp::x86::V3::try_new() {
        Some(simd) => pulp::Simd::vectorize(simd, op),
        None => pulp::Simd::vectorize(pulp::Scalar::new(), op),
    };
    #[cfg(not(target_arch = "x86_64"))]
    pulp::Arch::new().dispatch(op)
}

/// The explicit Euler step `P - h P B P` (paper sec. V), symmetrised:
/// `sym(P - ((P B) P) h)` with `sym(M) = (M + M^T) / 2`. It can leave the
/// positive-definite cone: with `P = L L^T` it equals `L (1 - h S) L^T`,
/// `S = L^T B L`, which is indefinite once `h lambda_max(S) > 1`.
///
/// # Floating point
/// The result is bit-for-bit that of the nalgebra expression
/// `symmetrize(&(p - p * b * p * h))`: each product is formed column by
/// column as `c_j = ((a_0 b_0j + a_1 b_1j) + a_2 b_2j) + a_3 b_3j` (`a_k` the
/// columns of the left factor), nalgebra's order for fixed-size products,
/// and the other steps are entrywise. Under pulp's runtime dispatch, on a
/// CPU with AVX2 each column is one four-wide register (one broadcast,
/// multiply and add per term); elsewhere the same operations run one
/// number at a time. Rust never fuses a multiply and an add, so the
/// instruction set does not change the result. The diagonal of the symmetrised matrix is
/// computed like every other entry, `(m_ii + m_ii) / 2`, so that overflow
/// behaves as before too.
#[inline]
pub fn euler_step(p: &Mat4, b: &Mat4, h: f64) -> Mat4 {
    let out = dispatch_four_wide(EulerStep { p: &p.data.0, b: &b.data.0, h });
    Mat4::from_data(nalgebra::ArrayStorage(out))
}

/// The congruence `P B P`, bit-for-bit the nalgebra expression `p * b * p`
/// (the products in nalgebra's order, as in [`euler_step`]), with one
/// four-wide register per column where the CPU has AVX2. The constant
/// pullback law's step is `f^-1(P_0 f^*(b) P_0)`.
#[inline]
pub fn congruence(p: &Mat4, b: &Mat4) -> Mat4 {
    dispatch_four_wide(Congruence { p, b })
}

/// [`congruence`] for pulp's dispatch.
struct Congruence<'a> {
    p: &'a Mat4,
    b: &'a Mat4,
}

impl pulp::WithSimd for Congruence<'_> {
    type Output = Mat4;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> Mat4 {
        product(simd, &product(simd, self.p, self.b), self.p)
    }
}

/// [`euler_step`] on column arrays, for pulp's dispatch.
struct EulerStep<'a> {
    p: &'a Columns,
    b: &'a Columns,
    h: f64,
}

/// [`euler_step`] inside a caller's own pulp dispatch (`simd`), so that a
/// loop over many links is dispatched once: the same bits as
/// [`euler_step`] (four-wide when `S` has four lanes, one number at a time
/// otherwise).
#[inline(always)]
pub fn euler_step_in<S: pulp::Simd>(simd: S, p: &Mat4, b: &Mat4, h: f64) -> Mat4 {
    let out = pulp::WithSimd::with_simd(EulerStep { p: &p.data.0, b: &b.data.0, h }, simd);
    Mat4::from_data(nalgebra::ArrayStorage(out))
}

impl pulp::WithSimd for EulerStep<'_> {
    type Output = Columns;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> Columns {
        let (p, h) = (self.p, self.h);
        if S::F64_LANES != 4 {
            return euler_step_scalar(p, self.b, h);
        }
        // One register per column. (No closures here: they would not
        // inherit the dispatched target features.)
        let pb = product4(simd, p, self.b);
        let q = product4(simd, &pb, p);
        let hs = simd.splat_f64s(h);
        let mut m = [[0.0; 4]; 4];
        for j in 0..4 {
            let mj = simd.sub_f64s(column4(simd, p, j), simd.mul_f64s(column4(simd, &q, j), hs));
            S::as_mut_simd_f64s(&mut m[j]).0[0] = mj;
        }
        let mt: Columns = [
            [m[0][0], m[1][0], m[2][0], m[3][0]],
            [m[0][1], m[1][1], m[2][1], m[3][1]],
            [m[0][2], m[1][2], m[2][2], m[3][2]],
            [m[0][3], m[1][3], m[2][3], m[3][3]],
        ];
        let half = simd.splat_f64s(0.5);
        let mut out = [[0.0; 4]; 4];
        for j in 0..4 {
            let oj = simd.mul_f64s(simd.add_f64s(column4(simd, &m, j), column4(simd, &mt, j)), half);
            S::as_mut_simd_f64s(&mut out[j]).0[0] = oj;
        }
        out
    }
}

/// [`euler_step`] one number at a time (CPUs without four-wide vectors).
#[inline(always)]
fn euler_step_scalar(p: &Columns, b: &Columns, h: f64) -> Columns {
    let pb = mul_columns(p, b);
    let q = mul_columns(&pb, p);
    let mut m = [[0.0; 4]; 4];
    for j in 0..4 {
        for r in 0..4 {
            m[j][r] = p[j][r] - q[j][r] * h;
        }
    }
    let mut out = [[0.0; 4]; 4];
    for j in 0..4 {
        for r in 0..4 {
            out[j][r] = (m[j][r] + m[r][j]) * 0.5;
        }
    }
    out
}

/// The exact step for `B` held constant: `(P^-1 + h B)^-1`, computed as
/// `L (1 + h L^T B L)^-1 L^T` without inverting `P`. The result is
/// positive-definite whenever it exists.
///
/// # Errors
/// [`SpdError::NotPositiveDefinite`] if `P` is not positive-definite, or if
/// `P^-1 + h B` is not (the continuous law would blow up within the step).
pub fn exact_inverse_step(p: &Mat4, b: &Mat4, h: f64) -> Result<Mat4, SpdError> {
    let c = Cholesky4::try_new(p, "P before the step")?;
    let l = c.l();
    let m = Mat4::identity() + l.transpose() * b * l * h;
    let k = Cholesky4::try_new(&symmetrize(&m), "1 + h L^T B L (that is, P^-1 + h B)")?;
    // L M^-1 L^T = Z Z^T with Z = L K^-T.
    let z = l * k.l_solve(&Mat4::identity()).transpose();
    Ok(symmetrize(&(z * z.transpose())))
}

/// The exponential retraction `P^1/2 expm(-h P^1/2 B P^1/2) P^1/2`, computed
/// as `W W^T` with `W = L expm(-h L^T B L / 2)` and `P = L L^T` (the Cholesky
/// factor gives the same matrix as the symmetric square root). As a product
/// `W W^T` with `W` invertible, the result is positive-definite by
/// construction; in floating point its smallest eigenvalue underflows only
/// when `h lambda_max(L^T B L)` exceeds about 700. The exponential is the
/// scaling-and-squaring Pade approximant [`crate::expm4`].
///
/// # Errors
/// [`SpdError::NotPositiveDefinite`] if `P` is not positive-definite.
pub fn retraction_step(p: &Mat4, b: &Mat4, h: f64) -> Result<Mat4, SpdError> {
    dispatch_four_wide(RetractionStep { p, b, h })
}

/// [`retraction_step`] for pulp's dispatch: the products four-wide where
/// the CPU has AVX2, bit for bit the nalgebra expression
/// `symmetrize(&(w * w.transpose()))` with
/// `w = l * expm4(&(symmetrize(&(l.transpose() * b * l)) * (-0.5 * h)))`
/// (tested against it).
struct RetractionStep<'a> {
    p: &'a Mat4,
    b: &'a Mat4,
    h: f64,
}

impl pulp::WithSimd for RetractionStep<'_> {
    type Output = Result<Mat4, SpdError>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> Result<Mat4, SpdError> {
        let c = Cholesky4::try_new(self.p, "P before the step")?;
        let l = c.l();
        let s = symmetrize(&product(simd, &product(simd, &l.transpose(), self.b), l));
        let w = product(simd, l, &expm4_in(simd, &(s * (-0.5 * self.h))));
        Ok(symmetrize(&product(simd, &w, &w.transpose())))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spd4::tests::{spd4, sym4};
    use crate::{Consistency, exp_map, natural_gradient};
    use proptest::prelude::*;

    /// The Euler step as it was first written, kept as the oracle of the
    /// column-wise [`euler_step`]: they must agree bit for bit.
    fn euler_step_oracle(p: &Mat4, b: &Mat4, h: f64) -> Mat4 {
        symmetrize(&(p - p * b * p * h))
    }

    fn assert_same_bits(got: &Mat4, want: &Mat4) {
        assert!(crate::spd4::tests::same_bits(got, want), "{got} vs {want}");
    }

    #[test]
    fn euler_step_is_bit_identical_to_the_nalgebra_expression_on_extreme_values() {
        // Overflow, underflow, signed zeros, infinities and NaN on top of the
        // random cases below.
        let special = [0.0, -0.0, 1e-310, -3e-308, 1e300, -1e300, f64::MAX, f64::INFINITY, f64::NAN, 1.5, -2.25];
        let mut k = 0u64;
        for h in [1e-3, 1.0, 1e300, -0.0] {
            for _ in 0..200 {
                let mut entry = || {
                    k = k.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                    special[(k >> 33) as usize % special.len()]
                };
                let mut p = Mat4::zeros();
                let mut b = Mat4::zeros();
                for i in 0..4 {
                    for j in i..4 {
                        let (x, y) = (entry(), entry());
                        p[(i, j)] = x;
                        p[(j, i)] = x;
                        b[(i, j)] = y;
                        b[(j, i)] = y;
                    }
                }
                let want = euler_step_oracle(&p, &b, h);
                assert_same_bits(&euler_step(&p, &b, h), &want);
                assert_same_bits(&congruence(&p, &b), &(p * b * p));
                let scalar = mul_columns(&mul_columns(&p.data.0, &b.data.0), &p.data.0);
                assert_same_bits(&Mat4::from_data(nalgebra::ArrayStorage(scalar)), &(p * b * p));
                let scalar = euler_step_scalar(&p.data.0, &b.data.0, h);
                assert_same_bits(&Mat4::from_data(nalgebra::ArrayStorage(scalar)), &want);
            }
        }
    }

    /// The retraction as first written, with nalgebra's products and LU:
    /// the oracle of the four-wide [`retraction_step`].
    fn retraction_step_oracle(p: &Mat4, b: &Mat4, h: f64) -> Result<Mat4, SpdError> {
        let c = Cholesky4::try_new(p, "P before the step")?;
        let l = c.l();
        let s = symmetrize(&(l.transpose() * b * l));
        let w = l * crate::spd4::tests::expm4_nalgebra(&(s * (-0.5 * h)));
        Ok(symmetrize(&(w * w.transpose())))
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 1000, rng_seed: proptest::test_runner::RngSeed::Fixed(52), ..ProptestConfig::default() })]

        #[test]
        fn retraction_step_is_bit_identical_to_the_nalgebra_expression(p in spd4(), b in sym4(), scale in -14.0..6.0f64) {
            // Steps from tiny to large (every Pade degree, with squarings).
            let h = 2f64.powf(scale);
            let want = retraction_step_oracle(&p, &b, h).unwrap();
            assert_same_bits(&retraction_step(&p, &b, h).unwrap(), &want);
            let scalar = pulp::WithSimd::with_simd(RetractionStep { p: &p, b: &b, h }, pulp::Scalar::new());
            assert_same_bits(&scalar.unwrap(), &want);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(51), ..ProptestConfig::default() })]

        #[test]
        fn euler_step_is_bit_identical_to_the_nalgebra_expression(p in spd4(), b in sym4(), h in -1.0..1.0f64, scale in -30..30i32) {
            let b = b * 2f64.powi(scale);
            assert_same_bits(&euler_step(&p, &b, h), &euler_step_oracle(&p, &b, h));
            let scalar = euler_step_scalar(&p.data.0, &b.data.0, h);
            assert_same_bits(&Mat4::from_data(nalgebra::ArrayStorage(scalar)), &euler_step_oracle(&p, &b, h));
            // Not only for symmetric arguments.
            let skewed = b + Mat4::from_fn(|i, j| (i as f64 - j as f64) * 0.37);
            assert_same_bits(&euler_step(&p, &skewed, h), &euler_step_oracle(&p, &skewed, h));
            assert_same_bits(&congruence(&p, &b), &(p * b * p));
            assert_same_bits(&congruence(&p, &skewed), &(p * skewed * p));
        }

        #[test]
        fn exact_step_solves_the_law_in_p_inverse(p in spd4(), b in sym4(), h in 1e-4..1e-2f64) {
            if let Ok(next) = exact_inverse_step(&p, &b, h) {
                let lhs = Cholesky4::new(&next).unwrap().inverse();
                let rhs = Cholesky4::new(&p).unwrap().inverse() + b * h;
                prop_assert!((lhs - rhs).norm() < 1e-7 * rhs.norm());
            }
        }

        #[test]
        fn retraction_is_the_exponential_map_of_the_natural_gradient(p in spd4(), b in sym4(), h in 1e-3..1.0f64) {
            let r = retraction_step(&p, &b, h).unwrap();
            let e = exp_map(&p, &(natural_gradient(&p, &b) * -h)).unwrap();
            prop_assert!((r - e).norm() < 1e-9 * e.norm());
        }

        #[test]
        fn all_steps_agree_to_first_order(p in spd4(), b in sym4()) {
            // Scale B to P so that h = 1e-3 is a small step.
            let c = Cholesky4::new(&p).unwrap();
            let s = (c.l().transpose() * b * c.l()).norm();
            let b = b / s;
            let mut gaps = Vec::new();
            for h in [1e-2, 5e-3] {
                let e = euler_step(&p, &b, h);
                let x = exact_inverse_step(&p, &b, h).unwrap();
                let r = retraction_step(&p, &b, h).unwrap();
                gaps.push(((x - e).norm() / p.norm(), (r - e).norm() / p.norm(), (r - x).norm() / p.norm()));
            }
            // Second-order differences: halving h divides each gap by about 4.
            for (a, b2) in [(gaps[0].0, gaps[1].0), (gaps[0].1, gaps[1].1), (gaps[0].2, gaps[1].2)] {
                prop_assert!(a < 2e-4, "gap {a}");
                prop_assert!(b2 < 0.3 * a + 1e-12, "{gaps:?}");
            }
        }

        #[test]
        fn retraction_never_leaves_the_cone(p in spd4(), b in spd4(), big in 1.0..20.0f64, sign in prop::bool::ANY) {
            // Huge steps: h lambda_max(L^T B L) = big.
            let c = Cholesky4::new(&p).unwrap();
            let s = c.l().transpose() * b * c.l();
            let lmax = crate::symmetric_eigen4(&s).0[3];
            let h = big / lmax * if sign { 1.0 } else { -1.0 };
            let r = retraction_step(&p, &b, h).unwrap();
            prop_assert!(Cholesky4::new(&r).is_some(), "{:?}", Consistency::of_matrix(&r));
            if sign {
                // The Euler step with the same gain has left the cone.
                let e = euler_step(&p, &b, h * 1.05);
                prop_assert!(!Consistency::of_matrix(&e).is_consistent());
            }
        }
    }

    #[test]
    fn exact_step_reports_blow_up() {
        // B = -2 P^-1 with h = 1: P^-1 + h B = -P^-1.
        let p = Mat4::from_diagonal(&nalgebra::Vector4::new(1.0, 2.0, 3.0, 4.0));
        let b = -Cholesky4::new(&p).unwrap().inverse() * 2.0;
        let err = exact_inverse_step(&p, &b, 1.0).unwrap_err();
        assert!(err.to_string().contains("P^-1 + h B"), "{err}");
        assert!(NaturalStep::Retraction.apply(&p, &b, 1.0).is_ok());
        let e = NaturalStep::Euler.apply(&p, &b, 1.0).unwrap();
        // Euler: P - P B P = P + 2 P = 3 P, here still definite (B < 0 pushes outwards).
        assert!((e - p * 3.0).norm() < 1e-12);
    }

    #[test]
    fn step_names_are_distinct() {
        let names: std::collections::HashSet<_> = NaturalStep::ALL.iter().map(|s| s.name()).collect();
        assert_eq!(names.len(), 3);
    }
}
