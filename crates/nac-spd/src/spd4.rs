//! Small fixed-size kernels for symmetric 4x4 matrices: Cholesky factor,
//! solves, inverse, log-determinant and eigen-decomposition. Nothing here
//! allocates.

use crate::SpdError;
use crate::columns::{product, product_dispatched};
use crate::update::dispatch_four_wide;
use nac_spatial::Mat4;

/// The Cholesky factor `L` (lower-triangular, positive diagonal) of a
/// symmetric positive-definite 4x4 matrix, `A = L L^T`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cholesky4 {
    l: Mat4,
}

impl Cholesky4 {
    /// Factors `a` (only its lower triangle is read). Returns `None` if a
    /// pivot is not positive (or not finite): `a` is not positive-definite.
    #[inline]
    pub fn new(a: &Mat4) -> Option<Self> {
        Self::factor(a).map(|l| Self { l })
    }

    /// Whether `a` is positive-definite: exactly whether [`Cholesky4::new`]
    /// succeeds (the same arithmetic), without keeping the factor. This is
    /// the per-tick consistency test of the adaptation laws; always inlined,
    /// so that the factor can stay in registers.
    #[inline(always)]
    pub fn is_positive_definite(a: &Mat4) -> bool {
        Self::factor(a).is_some()
    }

    /// [`Cholesky4::is_positive_definite`] of `N` matrices at once, one
    /// per lane of the same arithmetic: entry `l` is exactly the test of
    /// `a[l]` (the same operations in the same order, each correctly
    /// rounded, so the same pivots). The factorisations' square roots and
    /// divisions, long chains one after the other, overlap here; the
    /// adaptation laws test their links eight at a time with it
    /// (docs/benchmarks.md). A lane
    /// whose pivot fails goes on with meaningless numbers, which reach no
    /// other lane.
    #[inline(always)]
    pub fn are_positive_definite<const N: usize>(a: [&Mat4; N]) -> [bool; N] {
        let mut ok = [true; N];
        let mut l = [[[0.0f64; N]; 4]; 4];
        for j in 0..4 {
            let mut d: [f64; N] = std::array::from_fn(|m| a[m][(j, j)]);
            for k in 0..j {
                for m in 0..N {
                    d[m] -= l[j][k][m] * l[j][k][m];
                }
            }
            let root: [f64; N] = std::array::from_fn(|m| d[m].sqrt());
            for m in 0..N {
                // Not positive, NaN or infinite: the scalar test's three
                // cases are exactly the pivots outside (0, inf), NaN
                // included (it compares false), tested without branches.
                // The upper bound is tested on the root (finite exactly
                // when a positive pivot is), so that the two comparisons
                // are of different numbers and stay two vector compares
                // (of one number, the compiler turns them into a scalar
                // classification of its bits, lane by lane).
                ok[m] &= (d[m] > 0.0) & (root[m] < f64::INFINITY);
            }
            let d = root;
            let inv: [f64; N] = std::array::from_fn(|m| 1.0 / d[m]);
            l[j][j] = d;
            for i in (j + 1)..4 {
                let mut s: [f64; N] = std::array::from_fn(|m| a[m][(i, j)]);
                for k in 0..j {
                    for m in 0..N {
                        s[m] -= l[i][k][m] * l[j][k][m];
                    }
                }
                l[i][j] = std::array::from_fn(|m| s[m] * inv[m]);
            }
        }
        ok
    }

    /// The factor `L` of [`Cholesky4::new`].
    #[inline(always)]
    fn factor(a: &Mat4) -> Option<Mat4> {
        let mut l = Mat4::zeros();
        for j in 0..4 {
            let mut d = a[(j, j)];
            for k in 0..j {
                d -= l[(j, k)] * l[(j, k)];
            }
            // Not positive, NaN or infinite: not positive-definite.
            if d.is_nan() || d <= 0.0 || !d.is_finite() {
                return None;
            }
            let d = d.sqrt();
            l[(j, j)] = d;
            let inv = 1.0 / d;
            for i in (j + 1)..4 {
                let mut s = a[(i, j)];
                for k in 0..j {
                    s -= l[(i, k)] * l[(j, k)];
                }
                l[(i, j)] = s * inv;
            }
        }
        Some(l)
    }

    /// Factors `a`, or explains why it cannot: [`SpdError::NotPositiveDefinite`]
    /// (with its extreme eigenvalues) or [`SpdError::NonFinite`].
    pub fn try_new(a: &Mat4, what: &'static str) -> Result<Self, SpdError> {
        Self::new(a).ok_or_else(|| SpdError::not_pd(what, a))
    }

    /// The factor `L`.
    #[inline]
    pub fn l(&self) -> &Mat4 {
        &self.l
    }

    /// `log det A = 2 sum log L_ii`.
    #[inline]
    pub fn ln_det(&self) -> f64 {
        2.0 * (self.l[(0, 0)] * self.l[(1, 1)] * self.l[(2, 2)] * self.l[(3, 3)]).ln()
    }

    /// `L^-1 B` for a 4x4 `B` (forward substitution on each column).
    #[inline]
    pub fn l_solve(&self, b: &Mat4) -> Mat4 {
        let l = &self.l;
        let mut x = *b;
        for c in 0..4 {
            for i in 0..4 {
                let mut s = x[(i, c)];
                for k in 0..i {
                    s -= l[(i, k)] * x[(k, c)];
                }
                x[(i, c)] = s / l[(i, i)];
            }
        }
        x
    }

    /// `L^-1 B L^-T` for a symmetric `B`: the congruence that whitens `B`
    /// with respect to `A`.
    #[inline]
    pub fn whiten(&self, b: &Mat4) -> Mat4 {
        let y = self.l_solve(b); // L^-1 B
        let z = self.l_solve(&y.transpose()); // L^-1 (L^-1 B)^T = L^-1 B^T L^-T
        (z + z.transpose()) * 0.5
    }

    /// `A^-1`, symmetric by construction.
    #[inline]
    pub fn inverse(&self) -> Mat4 {
        let linv = self.l_solve(&Mat4::identity());
        // `linv^T linv`, bit for bit nalgebra's product, four-wide.
        let inv = product_dispatched(&linv.transpose(), &linv);
        (inv + inv.transpose()) * 0.5
    }

    /// `A^-1 B`.
    #[inline]
    pub fn solve(&self, b: &Mat4) -> Mat4 {
        let y = self.l_solve(b);
        // Back substitution with L^T.
        let l = &self.l;
        let mut x = y;
        for c in 0..4 {
            for i in (0..4).rev() {
                let mut s = x[(i, c)];
                for k in (i + 1)..4 {
                    s -= l[(k, i)] * x[(k, c)];
                }
                x[(i, c)] = s / l[(i, i)];
            }
        }
        x
    }
}

/// The matrix exponential of a 4x4 matrix, by scaling and squaring with a
/// diagonal Pade approximant of degree 3, 5, 7 or 9 (Higham, "The scaling and
/// squaring method for the matrix exponential revisited", SIAM J. Matrix
/// Anal. Appl. 26(4), 2005, with his thresholds `theta_m` on the 1-norm for
/// double precision). Used by the exponential retraction of the natural law,
/// where the argument is usually small and degree 3 or 5 suffices.
pub fn expm4(a: &Mat4) -> Mat4 {
    dispatch_four_wide(Expm4 { a })
}

/// [`expm4`] for pulp's dispatch.
struct Expm4<'a> {
    a: &'a Mat4,
}

impl pulp::WithSimd for Expm4<'_> {
    type Output = Mat4;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> Mat4 {
        expm4_in(simd, self.a)
    }
}

/// [`expm4`] inside a caller's pulp dispatch: the products four-wide
/// ([`crate::columns::product`]) and the Pade quotient by [`lu_solve4`],
/// both the same operations in the same order as the nalgebra expressions
/// they replace (`x * y`, `(v - u).lu().solve(&(v + u))`), so the same bits
/// on every instruction set (tested against those expressions).
#[inline(always)]
pub(crate) fn expm4_in<S: pulp::Simd>(simd: S, a: &Mat4) -> Mat4 {
    let Some((coeffs, squarings)) = pade_choice(a) else {
        return Mat4::from_element(f64::NAN);
    };
    let x = a * 2f64.powi(-squarings);
    let x2 = product(simd, &x, &x);
    // U = x * sum_k b_(2k+1) x^(2k), V = sum_k b_(2k) x^(2k).
    let mut u_even = Mat4::identity() * coeffs[1];
    let mut v = Mat4::identity() * coeffs[0];
    let mut power = Mat4::identity();
    let mut k = 2;
    while k < coeffs.len() {
        power = product(simd, &power, &x2);
        v += power * coeffs[k];
        if k + 1 < coeffs.len() {
            u_even += power * coeffs[k + 1];
        }
        k += 2;
    }
    let u = product(simd, &x, &u_even);
    let mut r = lu_solve4(&(v - u), &(v + u)).unwrap_or_else(|| Mat4::from_element(f64::NAN));
    for _ in 0..squarings {
        r = product(simd, &r, &r);
    }
    r
}

/// The diagonal Pade approximant [`expm4`] uses for `a` and the number of
/// squarings, by Higham's thresholds `theta_m` on the 1-norm (coefficients
/// `b_0..b_m` of degree 3, 5, 7 or 9); `None` for a non-finite norm.
fn pade_choice(a: &Mat4) -> Option<(&'static [f64], i32)> {
    const THETA: [f64; 4] = [1.495585217958292e-2, 2.53939833006323e-1, 9.504178996162932e-1, 2.097847961257068];
    const B3: [f64; 4] = [120.0, 60.0, 12.0, 1.0];
    const B5: [f64; 6] = [30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0];
    const B7: [f64; 8] = [17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0];
    const B9: [f64; 10] =
        [17643225600.0, 8821612800.0, 2075673600.0, 302702400.0, 30270240.0, 2162160.0, 110880.0, 3960.0, 90.0, 1.0];
    let norm1 = (0..4).map(|c| a.column(c).iter().map(|x| x.abs()).sum::<f64>()).fold(0.0, f64::max);
    if !norm1.is_finite() {
        return None;
    }
    Some(if norm1 <= THETA[0] {
        (&B3, 0)
    } else if norm1 <= THETA[1] {
        (&B5, 0)
    } else if norm1 <= THETA[2] {
        (&B7, 0)
    } else if norm1 <= THETA[3] {
        (&B9, 0)
    } else {
        (&B9, (norm1 / THETA[3]).log2().ceil() as i32)
    })
}

/// `a^-1 b` by LU factorisation with partial pivoting, or `None` when a
/// pivot is zero: nalgebra's `a.lu().solve(b)` for 4x4 matrices, operation
/// for operation (its `LU::new`, `permute_rows`,
/// `solve_lower_triangular_with_diag_mut` and `solve_upper_triangular_mut`
/// in nalgebra 0.35), without its generic views. Each pivot is the first
/// entry of largest magnitude on or below the diagonal; a zero pivot skips
/// its elimination step (and then fails the solve), as there.
///
/// The right-hand side is kept by rows, one array of its four columns per
/// row: its columns are solved independently by the same operations, so
/// the loops over them vectorise.
#[inline(always)]
fn lu_solve4(a: &Mat4, b: &Mat4) -> Option<Mat4> {
    // `m[c][r]` is entry `(r, c)`: column-major, as nalgebra stores it.
    let mut m = a.data.0;
    let mut pivots = [0usize; 4];
    for i in 0..4 {
        let mut piv = i;
        let mut largest = m[i][i].abs();
        for r in (i + 1)..4 {
            if m[i][r].abs() > largest {
                largest = m[i][r].abs();
                piv = r;
            }
        }
        pivots[i] = piv;
        let diag = m[i][piv];
        if diag == 0.0 {
            continue;
        }
        if piv != i {
            for col in &mut m {
                col.swap(i, piv);
            }
        }
        let inv_diag = 1.0 / diag;
        for r in (i + 1)..4 {
            m[i][r] *= inv_diag;
        }
        for c in (i + 1)..4 {
            let p = m[c][i];
            for r in (i + 1)..4 {
                m[c][r] -= p * m[i][r];
            }
        }
    }
    // Rows of `b`, permuted as the factorisation's rows were.
    let bc = &b.data.0;
    let mut x: [[f64; 4]; 4] = std::array::from_fn(|r| std::array::from_fn(|c| bc[c][r]));
    for (i, &piv) in pivots.iter().enumerate() {
        // (A zero pivot is the largest magnitude of its column, so `piv`
        // is `i` there: nalgebra records no swap for it either.)
        if piv != i {
            x.swap(i, piv);
        }
    }
    // L y = P b, unit diagonal.
    for i in 0..3 {
        for r in (i + 1)..4 {
            let l = m[i][r];
            for c in 0..4 {
                x[r][c] -= x[i][c] * l;
            }
        }
    }
    // U x = y.
    for i in (0..4).rev() {
        let d = m[i][i];
        if d == 0.0 {
            return None;
        }
        for c in 0..4 {
            x[i][c] /= d;
        }
        for r in 0..i {
            let u = m[i][r];
            for c in 0..4 {
                x[r][c] -= x[i][c] * u;
            }
        }
    }
    Some(Mat4::from_fn(|r, c| x[r][c]))
}

/// Eigenvalues (ascending) and orthonormal eigenvectors (as columns, in the
/// same order) of a symmetric 4x4 matrix, by cyclic Jacobi rotations.
///
/// Jacobi is accurate to a small multiple of `eps * |A|` in each eigenvalue
/// and converges quadratically; for 4x4 a handful of sweeps suffice. Only the
/// lower triangle is assumed symmetric with the upper one.
pub fn symmetric_eigen4(a: &Mat4) -> ([f64; 4], Mat4) {
    let mut m = *a;
    let mut v = Mat4::identity();
    for _sweep in 0..32 {
        let mut off = 0.0;
        for p in 0..4 {
            for q in (p + 1)..4 {
                off += m[(p, q)] * m[(p, q)];
            }
        }
        let scale: f64 = (0..4).map(|i| m[(i, i)] * m[(i, i)]).sum::<f64>() + off;
        if off <= 1e-34 * scale || off == 0.0 {
            break;
        }
        for p in 0..4 {
            for q in (p + 1)..4 {
                let apq = m[(p, q)];
                if apq == 0.0 {
                    continue;
                }
                let theta = (m[(q, q)] - m[(p, p)]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                // m <- J^T m J with the rotation in the (p, q) plane.
                for k in 0..4 {
                    let mkp = m[(k, p)];
                    let mkq = m[(k, q)];
                    m[(k, p)] = c * mkp - s * mkq;
                    m[(k, q)] = s * mkp + c * mkq;
                }
                for k in 0..4 {
                    let mpk = m[(p, k)];
                    let mqk = m[(q, k)];
                    m[(p, k)] = c * mpk - s * mqk;
                    m[(q, k)] = s * mpk + c * mqk;
                }
                for k in 0..4 {
                    let vkp = v[(k, p)];
                    let vkq = v[(k, q)];
                    v[(k, p)] = c * vkp - s * vkq;
                    v[(k, q)] = s * vkp + c * vkq;
                }
            }
        }
    }
    // Sort ascending, carrying the eigenvectors.
    let mut idx = [0usize, 1, 2, 3];
    idx.sort_by(|&i, &j| m[(i, i)].total_cmp(&m[(j, j)]));
    let mut vals = [0.0; 4];
    let mut vecs = Mat4::zeros();
    for (k, &i) in idx.iter().enumerate() {
        vals[k] = m[(i, i)];
        vecs.set_column(k, &v.column(i));
    }
    (vals, vecs)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Random symmetric positive-definite matrices with condition up to ~1e6.
    pub(crate) fn spd4() -> impl Strategy<Value = Mat4> {
        (gl4(), proptest::array::uniform4(-3.0..3.0f64)).prop_map(|(g, logs)| {
            let q = g.qr().q();
            let d = Mat4::from_diagonal(&nalgebra::Vector4::from(logs.map(f64::exp)));
            let m = q * d * q.transpose();
            (m + m.transpose()) * 0.5
        })
    }

    /// Random well-conditioned invertible 4x4 matrices.
    pub(crate) fn gl4() -> impl Strategy<Value = Mat4> {
        proptest::array::uniform16(-1.0..1.0f64).prop_map(|a| Mat4::from_row_slice(&a) + Mat4::identity() * 2.5)
    }

    /// Random symmetric 4x4 matrices.
    pub(crate) fn sym4() -> impl Strategy<Value = Mat4> {
        proptest::array::uniform16(-1.0..1.0f64).prop_map(|a| {
            let m = Mat4::from_row_slice(&a);
            m + m.transpose()
        })
    }

    #[test]
    fn four_tests_at_once_are_the_single_tests() {
        let spd = Mat4::new(4.0, 1.0, 0.5, 0.2, 1.0, 3.0, 0.3, 0.1, 0.5, 0.3, 2.0, 0.4, 0.2, 0.1, 0.4, 1.0);
        // Indefinite, semidefinite (a zero pivot), with a NaN, with an infinity
        // of either sign, a tiny positive scale, and one that fails only at the last pivot.
        let indefinite = Mat4::from_diagonal(&nalgebra::Vector4::new(1.0, -1.0, 1.0, 1.0));
        let semi = Mat4::from_diagonal(&nalgebra::Vector4::new(1.0, 1.0, 0.0, 1.0));
        let mut nan = spd;
        nan[(2, 1)] = f64::NAN;
        let mut inf = spd;
        inf[(3, 3)] = f64::INFINITY;
        let mut minus_inf = spd;
        minus_inf[(1, 1)] = f64::NEG_INFINITY;
        let tiny = spd * 1e-300;
        let mut last = spd;
        last[(3, 3)] = 0.0;
        let cases = [spd, indefinite, semi, nan, inf, minus_inf, tiny, last, Mat4::identity()];
        for a in &cases {
            for b in &cases {
                let four = [a, b, b, a];
                let got = Cholesky4::are_positive_definite(four);
                let want = four.map(Cholesky4::is_positive_definite);
                assert_eq!(got, want);
            }
        }
    }

    proptest! {
        #[test]
        fn four_tests_at_once_agree_on_random_symmetric_matrices(
            a in sym4(), b in spd4(), c in sym4(), d in spd4()
        ) {
            let four = [&a, &b, &c, &d];
            prop_assert_eq!(Cholesky4::are_positive_definite(four), four.map(Cholesky4::is_positive_definite));
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(41), ..ProptestConfig::default() })]

        #[test]
        fn cholesky_reconstructs_and_inverts(a in spd4(), b in sym4()) {
            let c = Cholesky4::new(&a).unwrap();
            let scale = a.norm();
            prop_assert!((c.l() * c.l().transpose() - a).norm() < 1e-13 * scale);
            let inv = c.inverse();
            prop_assert!((a * inv - Mat4::identity()).norm() < 1e-8);
            prop_assert!((a * c.solve(&b) - b).norm() < 1e-8 * (1.0 + b.norm()));
            let w = c.whiten(&b);
            prop_assert!((c.l() * w * c.l().transpose() - b).norm() < 1e-9 * (1.0 + b.norm()));
            prop_assert!((c.ln_det() - a.determinant().ln()).abs() < 1e-9);
        }

        #[test]
        fn cholesky_rejects_indefinite(a in spd4(), k in 0usize..4) {
            let (vals, vecs) = symmetric_eigen4(&a);
            let v = vecs.column(k).into_owned();
            // Flip one eigenvalue's sign.
            let bad = a - v * v.transpose() * (2.0 * vals[k]);
            prop_assert!(Cholesky4::new(&bad).is_none());
        }

        #[test]
        fn jacobi_eigen_decomposes(a in sym4()) {
            let (vals, vecs) = symmetric_eigen4(&a);
            let d = Mat4::from_diagonal(&nalgebra::Vector4::from(vals));
            prop_assert!((vecs * d * vecs.transpose() - a).norm() < 1e-13 * (1.0 + a.norm()));
            prop_assert!((vecs.transpose() * vecs - Mat4::identity()).norm() < 1e-13);
            prop_assert!(vals.windows(2).all(|w| w[0] <= w[1]));
            let reference = nalgebra::SymmetricEigen::new(a).eigenvalues;
            let mut r: Vec<f64> = reference.iter().copied().collect();
            r.sort_by(f64::total_cmp);
            for (x, y) in vals.iter().zip(&r) {
                prop_assert!((x - y).abs() < 1e-12 * (1.0 + a.norm()));
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(42), ..ProptestConfig::default() })]

        #[test]
        fn expm_matches_eigen_exponential(s in sym4(), scale in -12.0..3.0f64) {
            // Symmetric arguments with norms from 1e-5 to about 100.
            let a = s * 2f64.powf(scale);
            let (vals, vecs) = symmetric_eigen4(&a);
            let d = Mat4::from_diagonal(&nalgebra::Vector4::from(vals.map(f64::exp)));
            let reference = vecs * d * vecs.transpose();
            let ours = expm4(&a);
            prop_assert!((ours - reference).norm() < 1e-12 * reference.norm(), "{} vs {}", ours, reference);
        }

        #[test]
        fn expm_of_general_matrices_obeys_exp_of_sum(a in gl4(), t in 0.01..1.0f64) {
            // exp(tA) exp(tA) = exp(2tA) for any A.
            let a = (a - Mat4::identity() * 2.5) * t;
            let lhs = expm4(&a) * expm4(&a);
            let rhs = expm4(&(a * 2.0));
            prop_assert!((lhs - rhs).norm() < 1e-12 * rhs.norm());
        }
    }

    #[test]
    fn expm_special_cases() {
        assert_eq!(expm4(&Mat4::zeros()), Mat4::identity());
        let d = Mat4::from_diagonal(&nalgebra::Vector4::new(1.0, -2.0, 0.5, 30.0));
        let e = expm4(&d);
        for (k, x) in [1.0f64, -2.0, 0.5, 30.0].iter().enumerate() {
            assert!((e[(k, k)] - x.exp()).abs() < 1e-13 * x.exp());
        }
        assert!(expm4(&Mat4::from_element(f64::INFINITY)).iter().all(|x| x.is_nan()));
    }

    /// [`expm4`] as first written, with nalgebra's products and LU (and
    /// the same choice of approximant): the oracle of the four-wide
    /// products and [`lu_solve4`].
    pub(crate) fn expm4_nalgebra(a: &Mat4) -> Mat4 {
        let Some((coeffs, squarings)) = pade_choice(a) else {
            return Mat4::from_element(f64::NAN);
        };
        let x = a * 2f64.powi(-squarings);
        let x2 = x * x;
        let mut u_even = Mat4::identity() * coeffs[1];
        let mut v = Mat4::identity() * coeffs[0];
        let mut power = Mat4::identity();
        let mut k = 2;
        while k < coeffs.len() {
            power *= x2;
            v += power * coeffs[k];
            if k + 1 < coeffs.len() {
                u_even += power * coeffs[k + 1];
            }
            k += 2;
        }
        let u = x * u_even;
        let mut r = (v - u).lu().solve(&(v + u)).unwrap_or_else(|| Mat4::from_element(f64::NAN));
        for _ in 0..squarings {
            r = r * r;
        }
        r
    }

    /// Whether `a` and `b` are the same numbers bit for bit (any NaN equal to any NaN).
    pub(crate) fn same_bits(a: &Mat4, b: &Mat4) -> bool {
        a.iter().zip(b.iter()).all(|(x, y)| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()))
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, rng_seed: proptest::test_runner::RngSeed::Fixed(7), ..ProptestConfig::default() })]

        #[test]
        fn expm_gives_the_nalgebra_expressions_bits(entries in proptest::array::uniform16(-1.0..1.0f64), scale in -14.0..8.0f64, zeros in 0u16..u16::MAX) {
            // General and symmetric arguments, norms from 1e-4 to about 1000
            // (every Pade degree, with and without squarings), some entries
            // exactly zero.
            let mut a = Mat4::from_row_slice(&entries) * 2f64.powf(scale);
            for k in 0..16 {
                if zeros >> k & 1 == 1 && k % 3 == 0 {
                    a[k] = 0.0;
                }
            }
            prop_assert!(same_bits(&expm4(&a), &expm4_nalgebra(&a)), "{}", a);
            // The baseline instruction set, one number at a time.
            prop_assert!(same_bits(&expm4_in(pulp::Scalar::new(), &a), &expm4_nalgebra(&a)), "{}", a);
            let s = (a + a.transpose()) * 0.5;
            prop_assert!(same_bits(&expm4(&s), &expm4_nalgebra(&s)), "{}", s);
        }

        #[test]
        fn lu_solve_gives_nalgebras_bits(a in proptest::array::uniform16(-2.0..2.0f64), b in proptest::array::uniform16(-2.0..2.0f64), zeros in 0u16..u16::MAX) {
            // Pivoting in every order, and singular matrices (zeroed entries).
            let mut a = Mat4::from_row_slice(&a);
            for k in 0..16 {
                if zeros >> k & 1 == 1 {
                    a[k] = 0.0;
                }
            }
            let b = Mat4::from_row_slice(&b);
            let want = a.lu().solve(&b);
            let got = lu_solve4(&a, &b);
            prop_assert_eq!(want.is_some(), got.is_some());
            if let (Some(w), Some(g)) = (want, got) {
                prop_assert!(same_bits(&w, &g), "{} vs {}", w, g);
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 500, rng_seed: proptest::test_runner::RngSeed::Fixed(9), ..ProptestConfig::default() })]

        #[test]
        fn cholesky_inverse_gives_the_nalgebra_expressions_bits(a in spd4(), scale in -20..20i32) {
            let a = a * 2f64.powi(scale);
            let c = Cholesky4::new(&a).unwrap();
            let linv = c.l_solve(&Mat4::identity());
            let inv = linv.transpose() * linv;
            prop_assert!(same_bits(&c.inverse(), &((inv + inv.transpose()) * 0.5)));
        }
    }

    #[test]
    fn expm_and_lu_edge_cases_give_nalgebras_bits() {
        let mut cases =
            vec![Mat4::zeros(), Mat4::identity() * -0.0, Mat4::from_element(1e-300), Mat4::identity() * 700.0];
        let mut nan = Mat4::identity() * 0.1;
        nan[(1, 2)] = f64::NAN;
        cases.push(nan);
        // A rank-one argument and one whose LU needs every row swap.
        cases.push(Mat4::from_fn(|r, c| (r + 1) as f64 * (c as f64 - 1.5) * 0.05));
        cases.push(Mat4::from_fn(|r, c| if r + c == 3 { 0.2 } else { 1e-3 * r as f64 }));
        for a in &cases {
            assert!(same_bits(&expm4(a), &expm4_nalgebra(a)), "{a}");
            let b = Mat4::from_fn(|r, c| (r * 4 + c) as f64 - 7.5);
            let (want, got) = (a.lu().solve(&b), lu_solve4(a, &b));
            assert_eq!(want.is_some(), got.is_some(), "{a}");
            if let (Some(w), Some(g)) = (want, got) {
                assert!(same_bits(&w, &g), "{a}: {w} vs {g}");
            }
        }
    }

    #[test]
    fn cholesky_rejects_nan() {
        let mut a = Mat4::identity();
        a[(2, 2)] = f64::NAN;
        assert!(Cholesky4::new(&a).is_none());
        assert!(matches!(Cholesky4::try_new(&a, "test"), Err(SpdError::NonFinite { what: "test" })));
    }
}
