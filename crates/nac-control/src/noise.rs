//! Noisy initial estimates (paper sec. V-A): `phi_hat_i(0) = phi_i (1 + eps_i)`.

use nac_multibody::Model;
use nac_spd::{Vec10, is_consistent};
use rand::Rng;
use rand_distr::{Distribution, Normal};

/// A multiplicatively perturbed copy of `truth`: for each body in `links`,
/// every one of its 10 parameters is multiplied by `1 + eps` with `eps`
/// drawn from a zero-mean Gaussian of standard deviation `sigma` truncated to
/// `[-sigma, sigma]` (by rejection, so the density inside is the Gaussian's,
/// renormalised). Truncation does not keep the estimate consistent (for
/// links whose centre of mass is far from the joint frame, `f(phi_hat)`
/// loses definiteness under much smaller noise), so a link whose estimate is
/// inconsistent is drawn again. Because the links are perturbed
/// independently, redrawing each link until it is consistent gives exactly
/// the distribution of redrawing the whole estimate until all links are,
/// at a fraction of the cost. Returns the estimate and the number of link
/// redraws.
///
/// `sigma = 0` returns the truth. The random stream is consumed in a fixed
/// order (links in the given order, parameters in `phi` order), so a seeded
/// `rng` gives the same estimate on every machine.
///
/// # Panics
/// If `sigma` is negative or not finite, or a link index is out of range.
pub fn perturbed_estimate(truth: &Model, links: &[usize], sigma: f64, rng: &mut impl Rng) -> (Model, usize) {
    assert!(sigma.is_finite() && sigma >= 0.0, "noise level sigma must be finite and non-negative");
    let mut estimate = truth.clone();
    if sigma == 0.0 {
        return (estimate, 0);
    }
    let normal = Normal::new(0.0, sigma).expect("sigma is finite and positive");
    let mut redraws = 0;
    for &b in links {
        let phi = truth.link_params(b);
        loop {
            let noisy = Vec10::from_fn(|k, _| phi[k] * (1.0 + truncated_normal(&normal, sigma, rng)));
            if is_consistent(&noisy) {
                estimate.set_link_params(b, &noisy);
                break;
            }
            redraws += 1;
        }
    }
    (estimate, redraws)
}

/// A draw of `N(0, sigma^2)` conditioned on `|x| <= sigma` (by rejection).
fn truncated_normal(normal: &Normal<f64>, sigma: f64, rng: &mut impl Rng) -> f64 {
    loop {
        let e: f64 = normal.sample(rng);
        if e.abs() <= sigma {
            return e;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn wam() -> Model {
        Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/wam7.urdf")).unwrap()
    }

    #[test]
    fn noise_is_bounded_seeded_and_consistent() {
        let truth = wam();
        let links: Vec<usize> = (0..7).collect();
        let mut r1 = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let mut r2 = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let (a, _) = perturbed_estimate(&truth, &links, 0.4, &mut r1);
        let (b, _) = perturbed_estimate(&truth, &links, 0.4, &mut r2);
        assert_eq!(a.params(), b.params());
        let mut any_changed = false;
        for i in 0..7 {
            assert!(is_consistent(a.link_params(i)));
            for k in 0..10 {
                let (t, e) = (truth.link_params(i)[k], a.link_params(i)[k]);
                if t != 0.0 {
                    let ratio = e / t - 1.0;
                    assert!(ratio.abs() <= 0.4 + 1e-12, "link {i} param {k}: {ratio}");
                    any_changed |= ratio.abs() > 1e-3;
                } else {
                    assert_eq!(e, 0.0);
                }
            }
        }
        assert!(any_changed);
        assert_eq!(perturbed_estimate(&truth, &links, 0.0, &mut r1).0.params(), truth.params());
    }

    #[test]
    fn truncated_normal_has_the_right_spread() {
        // N(0, s) truncated to [-s, s] has std s * sqrt(1 - 2 phi(1) / (2 Phi(1) - 1)) = 0.5396 s.
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        let normal = Normal::new(0.0, 0.2).unwrap();
        let xs: Vec<f64> = (0..40_000).map(|_| truncated_normal(&normal, 0.2, &mut r)).collect();
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let std = (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64).sqrt();
        assert!(xs.iter().all(|x| x.abs() <= 0.2));
        assert!(mean.abs() < 0.003, "mean {mean}");
        assert!((std - 0.2 * 0.5396).abs() < 0.002, "std {std}");
    }
}
