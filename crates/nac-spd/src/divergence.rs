//! The log-det Bregman divergence on positive-definite matrices (paper
//! sec. III-D, eq. 18-20).

use crate::spd4::Cholesky4;
use crate::{Mat4, SpdError, Vec10, pseudo_inertia};

/// The Bregman divergence of `F(P) = -log det P` (paper eq. 18):
///
/// $$ D(P\,\|\,Q) = \log\frac{|Q|}{|P|} + \mathrm{tr}(Q^{-1}P) - 4
///    = \sum_i \left(\lambda_i - \log\lambda_i - 1\right) $$
///
/// with `lambda_i` the eigenvalues of `Q^-1 P` (eq. 19). It is non-negative,
/// zero only at `P = Q`, not symmetric, and invariant under `P -> G P G^T`
/// for every invertible `G`. Computed from the Cholesky factors
/// `P = L_P L_P^T`, `Q = L_Q L_Q^T` as
/// `2 sum log(L_Q,ii / L_P,ii) + |L_Q^-1 L_P|_F^2 - 4`.
///
/// # Errors
/// [`SpdError::NotPositiveDefinite`] if `P` or `Q` is not positive-definite.
pub fn bregman_divergence(p: &Mat4, q: &Mat4) -> Result<f64, SpdError> {
    let lp = Cholesky4::try_new(p, "P (first argument of the divergence)")?;
    let lq = Cholesky4::try_new(q, "Q (second argument of the divergence)")?;
    let m = lq.l_solve(lp.l());
    let d = lq.ln_det() - lp.ln_det() + m.norm_squared() - 4.0;
    // Rounding can leave a tiny negative number at P = Q.
    Ok(d.max(0.0))
}

/// The divergence between parameter vectors, `D(f(phi) || f(psi))` (eq. 20).
///
/// In the paper's Lyapunov function (eq. 25) the true parameters come first:
/// `V_p = gamma sum_i D(f(phi_i) || f(phi_hat_i))`.
///
/// # Errors
/// [`SpdError::NotPositiveDefinite`] if either is physically inconsistent.
pub fn bregman_divergence_params(phi: &Vec10, psi: &Vec10) -> Result<f64, SpdError> {
    bregman_divergence(&pseudo_inertia(phi), &pseudo_inertia(psi))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spd4::symmetric_eigen4;
    use crate::spd4::tests::{gl4, spd4, sym4};
    use crate::{metric_inner, update};
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 512, rng_seed: proptest::test_runner::RngSeed::Fixed(21), ..ProptestConfig::default() })]

        #[test]
        fn matches_eigenvalue_form(p in spd4(), q in spd4()) {
            let d = bregman_divergence(&p, &q).unwrap();
            let lq = Cholesky4::new(&q).unwrap();
            let (lams, _) = symmetric_eigen4(&lq.whiten(&p));
            let by_eig: f64 = lams.iter().map(|l| l - l.ln() - 1.0).sum();
            prop_assert!((d - by_eig).abs() < 1e-8 * (1.0 + by_eig));
        }

        #[test]
        fn non_negative_and_zero_only_at_equality(p in spd4(), q in spd4()) {
            prop_assert!(bregman_divergence(&p, &q).unwrap() >= 0.0);
            prop_assert!(bregman_divergence(&p, &p).unwrap() < 1e-12);
            let dist = (p - q).norm() / p.norm().max(q.norm());
            if dist > 1e-3 {
                prop_assert!(bregman_divergence(&p, &q).unwrap() > 0.0);
            }
        }

        #[test]
        fn affine_invariant(p in spd4(), q in spd4(), g in gl4()) {
            let d = bregman_divergence(&p, &q).unwrap();
            let gp = g * p * g.transpose();
            let gq = g * q * g.transpose();
            let dg = bregman_divergence(&((gp + gp.transpose()) * 0.5), &((gq + gq.transpose()) * 0.5)).unwrap();
            prop_assert!((d - dg).abs() < 1e-6 * (1.0 + d));
        }

        #[test]
        fn second_order_agreement_with_metric(p in spd4(), x in sym4()) {
            // Remark 2: D(P || P + e X) = 1/2 g_P(e X, e X) + O(e^3).
            let x = p * x * p; // a perturbation on the scale of P
            let g = metric_inner(&p, &x, &x).unwrap();
            let mut errs = Vec::new();
            for e in [1e-2, 5e-3] {
                let e = e / g.sqrt();
                let d = bregman_divergence(&p, &update::symmetrize(&(p + x * e))).unwrap();
                let quad = 0.5 * e * e * g;
                errs.push((d - quad).abs() / quad);
            }
            // Relative error is O(e): it must be small and shrink about linearly
            // (down to the level where the cubic term happens to be tiny).
            prop_assert!(errs[0] < 0.05, "relative error {}", errs[0]);
            prop_assert!(errs[1] < 0.6 * errs[0] + 1e-4, "{:?}", errs);
        }
    }

    #[test]
    fn rejects_inconsistent_arguments() {
        let mut bad = Mat4::identity();
        bad[(3, 3)] = -1.0;
        let err = bregman_divergence(&bad, &Mat4::identity()).unwrap_err();
        assert!(err.to_string().contains("first argument"), "{err}");
        let err = bregman_divergence(&Mat4::identity(), &bad).unwrap_err();
        assert!(err.to_string().contains("second argument"), "{err}");
    }
}
