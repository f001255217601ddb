//! Geometric identification on the WAM: exact recovery of the torques from
//! noiseless exciting data, the truth from a true prior, consistency where
//! least squares loses it, held-out prediction, monotone Newton iterations,
//! derivatives against finite differences, and the errors.

mod common;

use common::*;
use nac_identify::*;
use nac_multibody::SignFunction;

const SIGN: SignFunction = SignFunction::Tanh { velocity_scale: 0.05 };
const ALL: [usize; 7] = [0, 1, 2, 3, 4, 5, 6];

fn dataset(s: &Samples) -> Dataset {
    Dataset::new(&wam(), s, &ALL, TorqueForm::Acceleration, None, SIGN).unwrap()
}

/// Relative RMS torque error of `params` on `held_out`.
fn prediction_error(params: &[nac_spd::Vec10], held_out: &Dataset) -> f64 {
    held_out.fit(&flat(params)).1
}

fn exciting(noise: f64, seed: u64) -> Samples {
    samples(&wam(), sines(7, 0.6, 0.9, 0.0), 0.01, 1500, noise, seed)
}

/// Small motions of the first three joints only, the others still: many
/// parameter combinations are not excited.
fn poor(noise: f64, seed: u64) -> Samples {
    let s = sines(7, 0.15, 0.6, 0.4);
    samples(&wam(), move |t, j| if j < 3 { s(t, j) } else { (0.3, 0.0, 0.0) }, 0.01, 400, noise, seed)
}

fn held_out() -> Dataset {
    dataset(&samples(&wam(), sines(7, 0.7, 1.1, 2.0), 0.01, 800, 0.0, 0))
}

#[test]
fn noiseless_exciting_data_reproduces_the_torques() {
    let truth = wam();
    let data = dataset(&exciting(0.0, 1));
    let prior = perturbed(&truth, 0.3, 7);
    // The divergence biases the fit by O(gamma): at 1e-12 it is ~2e-9.
    let opts = IdentifyOptions { gamma: 1e-12, ..IdentifyOptions::default() };
    let id = identify(&truth, &data, &prior, &opts).unwrap();
    assert!(id.newton.converged, "{:?}", id.newton);
    assert!(id.newton.iterations <= 50, "{} iterations", id.newton.iterations);
    assert!(id.fit_relative < 1e-8, "relative fit {}", id.fit_relative);
    // The identifiable combinations are recovered: other motions are predicted too.
    let e = prediction_error(&id.params, &held_out());
    assert!(e < 1e-7, "held-out relative error {e}");
    assert!(id.margins.iter().all(|&m| m > 0.0), "{:?}", id.margins);
    // Not trivially: the prior predicts badly.
    assert!(prediction_error(&prior, &held_out()) > 1e-2);
}

#[test]
fn a_prior_equal_to_the_truth_returns_the_truth() {
    // Noiseless data, exciting and poorly exciting: the data term and the
    // divergence are both zero at the truth, so it is the minimiser whether
    // or not the data determine every direction.
    // `identify` starts Newton at the prior, that is at the answer, so the
    // iteration is also started 20 % away from it, where it has to find
    // its way back (through directions the poor data do not excite, by the
    // divergence alone).
    let truth = wam();
    let prior = truth_params(&truth);
    let away = perturbed(&truth, 0.2, 41);
    for samples in [exciting(0.0, 2), poor(0.0, 2)] {
        let data = dataset(&samples);
        let id = identify(&truth, &data, &prior, &IdentifyOptions::default()).unwrap();
        for (a, b) in id.params.iter().zip(&prior) {
            assert!((a - b).norm() <= 1e-9 * b.norm(), "{a:?} vs {b:?}");
        }
        assert!(id.newton.converged);
        let stats = Statistics::from_dataset(&data);
        let r = identify_from_statistics(&stats, &prior, Some(&away), &IdentifyOptions::default()).unwrap();
        assert!(r.converged && r.iterations >= 2, "{} iterations", r.iterations);
        for (a, b) in r.params.iter().zip(&prior) {
            assert!((a - b).norm() <= 1e-7 * b.norm(), "from a perturbed start: {a:?} vs {b:?}");
        }
    }
}

#[test]
fn objective_decreases_at_every_newton_step_and_the_history_is_exact() {
    let truth = wam();
    let data = dataset(&exciting(0.5, 3));
    let prior = perturbed(&truth, 0.4, 11);
    let id = identify(&truth, &data, &prior, &IdentifyOptions { gamma: 1e-3, ..Default::default() }).unwrap();
    let h = &id.newton.history;
    assert!(h.len() >= 3, "{h:?}");
    for w in h.windows(2) {
        assert!(w[1] < w[0], "objective rose: {h:?}");
    }
    // The accumulated changes agree with the objective evaluated from the residual.
    let last = *h.last().unwrap();
    assert!((last - id.objective.total).abs() <= 1e-9 * h[0], "{last} vs {}", id.objective.total);
    assert!(id.newton.converged && id.newton.iterations <= 50, "{:?}", id.newton);
}

#[test]
fn gradient_and_hessian_agree_with_finite_differences() {
    let truth = wam();
    let data = dataset(&exciting(0.3, 4));
    let prior = perturbed(&truth, 0.3, 5);
    let ellipsoids: Vec<_> = prior.iter().map(|p| BoundingEllipsoid::equivalent(p, 3.0).unwrap().q_matrix()).collect();
    for barrier in [None, Some((&ellipsoids[..], 0.7))] {
        let obj = Objective::new(&data, &prior, 0.05, barrier).unwrap();
        // A feasible point away from the prior.
        let x: Vec<f64> = flat(&perturbed(&truth, 0.2, 6));
        assert!(obj.feasible(&x));
        let dim = obj.dim();
        let mut g = vec![0.0; dim];
        obj.gradient(&x, &mut g).unwrap();
        let hess = obj.hessian(&x).unwrap();
        let mut gp = vec![0.0; dim];
        let mut gm = vec![0.0; dim];
        let (mut worst_g, mut worst_h) = (0.0f64, 0.0f64);
        let gscale = g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let hscale = (0..dim).fold(0.0f64, |m, i| m.max(hess[(i, i)].abs()));
        for k in 0..dim {
            let step = 1e-6 * x[k].abs().max(1e-3);
            let mut d = vec![0.0; dim];
            d[k] = step;
            let plus = obj.change(&x, &d).unwrap();
            d[k] = -step;
            let minus = obj.change(&x, &d).unwrap();
            worst_g = worst_g.max(((plus - minus) / (2.0 * step) - g[k]).abs());
            let mut xp = x.clone();
            xp[k] += step;
            let mut xm = x.clone();
            xm[k] -= step;
            obj.gradient(&xp, &mut gp).unwrap();
            obj.gradient(&xm, &mut gm).unwrap();
            for i in 0..dim {
                worst_h = worst_h.max(((gp[i] - gm[i]) / (2.0 * step) - hess[(i, k)]).abs());
            }
        }
        assert!(worst_g < 1e-5 * gscale, "gradient: {worst_g} (scale {gscale})");
        assert!(worst_h < 1e-5 * hscale, "Hessian: {worst_h} (scale {hscale})");
    }
}

#[test]
fn poor_noisy_data_keep_every_link_consistent_where_least_squares_does_not() {
    let truth = wam();
    let data = dataset(&poor(0.3, 8));
    let ls = least_squares(&data);
    assert!(ls.rank < data.cols(), "poor data should not determine every parameter (rank {})", ls.rank);
    assert!(ls.margins.iter().any(|&m| m < 0.0), "least squares stayed consistent: {:?}", ls.margins);
    let prior = perturbed(&truth, 0.3, 9);
    let id = identify(&truth, &data, &prior, &IdentifyOptions { gamma: 1e-3, ..Default::default() }).unwrap();
    assert!(id.margins.iter().all(|&m| m > 0.0), "{:?}", id.margins);
    assert!(id.newton.converged && id.newton.iterations <= 50, "{:?}", id.newton);
    // And it predicts other motions better.
    let held = held_out();
    let (e_geo, e_ls) = (prediction_error(&id.params, &held), prediction_error(&ls.params, &held));
    assert!(e_geo < e_ls, "held-out: geometric {e_geo}, least squares {e_ls}");
}

#[test]
fn on_exciting_noisy_data_held_out_prediction_is_no_worse_than_least_squares() {
    let truth = wam();
    let held = held_out();
    for seed in [10, 11] {
        let data = dataset(&exciting(0.5, seed));
        let ls = least_squares(&data);
        let prior = perturbed(&truth, 0.3, seed + 100);
        let id = identify(&truth, &data, &prior, &IdentifyOptions { gamma: 1e-6, ..Default::default() }).unwrap();
        let (e_geo, e_ls) = (prediction_error(&id.params, &held), prediction_error(&ls.params, &held));
        assert!(e_geo <= 1.01 * e_ls, "seed {seed}: geometric {e_geo}, least squares {e_ls}");
        assert!(id.margins.iter().all(|&m| m > 0.0));
    }
}

#[test]
fn bounding_ellipsoids_are_respected() {
    let truth = wam();
    let data = dataset(&poor(0.3, 12));
    let prior = perturbed(&truth, 0.3, 13);
    let ell: Vec<_> = prior.iter().map(|p| BoundingEllipsoid::equivalent(p, 2.0).unwrap()).collect();
    // The equivalent ellipsoid of a uniform solid ellipsoid is itself, and
    // tr(Q P) = m (1 - E|u|^2) = 2 m / 5 for it (E|u|^2 = 3/5 in the unit ball).
    let solid = nac_spd::Shape::Ellipsoid { semi_axes: [0.1, 0.2, 0.3] }.params(2.0).unwrap();
    let e1 = BoundingEllipsoid::equivalent(&solid, 1.0).unwrap();
    let mut axes: Vec<f64> = e1.semi_axes.iter().copied().collect();
    axes.sort_by(f64::total_cmp);
    assert!(
        (axes[0] - 0.1).abs() < 1e-12 && (axes[1] - 0.2).abs() < 1e-12 && (axes[2] - 0.3).abs() < 1e-12,
        "{axes:?}"
    );
    assert!((e1.margin(&solid) - 0.8).abs() < 1e-12, "{}", e1.margin(&solid));
    let opts = IdentifyOptions { gamma: 1e-3, ellipsoids: Some((ell.clone(), 1e-4)), ..Default::default() };
    let id = identify(&truth, &data, &prior, &opts).unwrap();
    for (e, p) in ell.iter().zip(&id.params) {
        assert!(e.margin(p) > 0.0);
    }
    assert!(id.newton.converged, "{:?}", id.newton);
    // A point mass outside the ellipsoid has a negative margin.
    let far = point_mass(1.0, nac_spatial::Vec3::new(10.0, 0.0, 0.0));
    assert!(ell[0].margin(&far) < 0.0);
}

/// `s` without accelerations and with each torque held over its interval.
/// The torques of `samples` are continuous (RNEA along a smooth path), which
/// the filtered form's zero-order hold does not assume: hold each as the
/// interval mean of its two ends, which keeps the filter's second order.
fn held(mut s: Samples) -> Samples {
    s.qdd = None;
    let n = s.n;
    let mut held = s.tau.clone();
    for k in 0..s.len() - 1 {
        for j in 0..n {
            held[k * n + j] = 0.5 * (s.tau[k * n + j] + s.tau[(k + 1) * n + j]);
        }
    }
    s.tau = held;
    s
}

/// The filtered-form system of `s` (bandwidth 20 rad/s) on the WAM, and the
/// true parameters' relative residual in it (the filter's discretisation).
fn filtered(s: &Samples) -> (Dataset, f64) {
    let truth = wam();
    let data = Dataset::new(&truth, s, &ALL, TorqueForm::Filtered { bandwidth: 20.0 }, None, SIGN).unwrap();
    let (_, rel) = data.fit(&flat(&truth_params(&truth)));
    (data, rel)
}

#[test]
fn ten_thousand_samples_identify_within_fifty_newton_steps_in_both_forms() {
    // The size of the benchmark (`cargo bench -p nac-identify`): 10 000
    // samples, 70 unknowns, from a prior 30 % off.
    let truth = wam();
    let prior = perturbed(&truth, 0.3, 31);
    let opts = IdentifyOptions { gamma: 1e-12, ..IdentifyOptions::default() };
    let exact = samples(&truth, sines(7, 0.6, 0.9, 0.0), 0.01, 10_000, 0.0, 3);
    let id = identify(&truth, &dataset(&exact), &prior, &opts).unwrap();
    // Measured: 3 iterations in each form; the bound is 50.
    assert!(id.newton.converged && id.newton.iterations <= 10, "{:?}", id.newton);
    assert!(id.fit_relative < 1e-8, "acceleration form: fit {}", id.fit_relative);
    // The filtered form at 1 kHz (10 s), its torques held.
    let (data, rel) = filtered(&held(samples(&truth, sines(7, 0.6, 0.9, 0.0), 1e-3, 10_000, 0.0, 3)));
    let id = identify(&truth, &data, &prior, &opts).unwrap();
    assert!(id.newton.converged && id.newton.iterations <= 10, "{:?}", id.newton);
    assert!(id.fit_relative <= 2.0 * rel, "filtered form: fit {} vs truth {rel}", id.fit_relative);
    // Measured 6.6e-7: the filter's residual, not the identification's.
    let e = prediction_error(&id.params, &held_out());
    assert!(e < 1e-5, "held-out relative error {e}");
}

#[test]
fn filtered_form_identifies_from_held_torques_without_accelerations() {
    // Exact samples of a motion whose torque is held between samples are not
    // available from RNEA; instead check that the filtered system of the
    // exact data reproduces W Phi = tau_f for the truth to the filter's order.
    let truth = wam();
    let (data, rel) = filtered(&held(samples(&truth, sines(7, 0.5, 0.9, 0.0), 1e-3, 3000, 0.0, 0)));
    assert!(rel < 1e-5, "relative residual of the truth {rel}");
    let prior = perturbed(&truth, 0.3, 21);
    let id = identify(&truth, &data, &prior, &IdentifyOptions { gamma: 1e-12, ..Default::default() }).unwrap();
    assert!(id.fit_relative <= 2.0 * rel, "fit {} vs truth {rel}", id.fit_relative);
    let e = prediction_error(&id.params, &held_out());
    assert!(e < 1e-3, "held-out relative error {e}");
}

#[test]
fn bad_samples_and_settings_are_refused_with_the_place_at_fault() {
    let truth = wam();
    let good = exciting(0.0, 0).slice(0..20);
    let mut s = good.clone();
    s.qd[3 * 7 + 2] = f64::NAN;
    let err = Dataset::new(&truth, &s, &ALL, TorqueForm::Acceleration, None, SIGN).unwrap_err();
    assert_eq!(err, IdentifyError::NonFinite { sample: 3, t: good.t[3], what: "qd2".into() });
    let mut s = good.clone();
    s.t[5] = s.t[4];
    let err = Dataset::new(&truth, &s, &ALL, TorqueForm::Acceleration, None, SIGN).unwrap_err();
    assert!(err.to_string().contains("sample 5"), "{err}");
    let err = Dataset::new(&truth, &good.slice(0..9), &ALL, TorqueForm::Acceleration, None, SIGN).unwrap_err();
    assert_eq!(err, IdentifyError::TooFewSamples { rows: 63, params: 70 });
    let mut s = good.clone();
    s.n = 6;
    assert!(matches!(
        Dataset::new(&truth, &s, &ALL, TorqueForm::Acceleration, None, SIGN),
        Err(IdentifyError::Samples(_))
    ));
    assert!(matches!(
        Dataset::new(&truth, &good, &[0, 0], TorqueForm::Acceleration, None, SIGN),
        Err(IdentifyError::BadLink(_))
    ));
    let mut no_qdd = good.clone();
    no_qdd.qdd = None;
    assert!(Dataset::new(&truth, &no_qdd, &ALL, TorqueForm::Acceleration, None, SIGN).is_err());
    let data = dataset(&good);
    let mut prior = truth_params(&truth);
    prior[4] = point_mass(1.0, nac_spatial::Vec3::new(0.1, 0.0, 0.0));
    let err = identify(&truth, &data, &prior, &IdentifyOptions::default()).unwrap_err();
    assert!(matches!(&err, IdentifyError::InconsistentPrior { link, .. } if link == truth.body_name(4)), "{err}");
    let err = identify(&truth, &data, &truth_params(&truth), &IdentifyOptions { gamma: 0.0, ..Default::default() })
        .unwrap_err();
    assert!(matches!(err, IdentifyError::InvalidSetting { .. }));
}

#[test]
fn statistics_give_the_minimiser_of_the_samples() {
    let truth = wam();
    let data = dataset(&exciting(0.5, 11));
    let prior = perturbed(&truth, 0.3, 12);
    let opts = IdentifyOptions { gamma: 1e-4, ..IdentifyOptions::default() };
    let from_samples = identify(&truth, &data, &prior, &opts).unwrap();
    // Accumulated sample by sample (n rows each), and in one go from the dataset.
    let n = data.joints();
    let cols = data.cols();
    let mut stats = Statistics::new(cols);
    let (a, y) = (data.matrix(), data.rhs());
    for k in 0..data.rows() / n {
        let block: Vec<f64> = (0..cols).flat_map(|c| (0..n).map(move |j| a[(k * n + j, c)])).collect();
        let rhs: Vec<f64> = (0..n).map(|j| y[(k * n + j, 0)]).collect();
        stats.add(&block, &rhs, 1.0).unwrap();
    }
    let whole = Statistics::from_dataset(&data);
    for s in [&stats, &whole] {
        let r = identify_from_statistics(s, &prior, None, &opts).unwrap();
        assert!(r.converged, "{r:?}");
        assert_same(&r.params, &from_samples.params);
    }
    // A warm start elsewhere reaches the same minimiser.
    let start = perturbed(&truth, 0.2, 13);
    let r = identify_from_statistics(&stats, &prior, Some(&start), &opts).unwrap();
    assert_same(&r.params, &from_samples.params);
    // Forgetting scales every statistic and leaves the minimiser alone.
    let mut half = stats.clone();
    half.forget(0.5).unwrap();
    let r = identify_from_statistics(&half, &prior, None, &opts).unwrap();
    assert_same(&r.params, &from_samples.params);
}

/// The two minimisers agree to `1e-9` relative per link: the data's
/// Hessian is ill-conditioned (the combinations the motion barely excites
/// are held by the divergence alone) and the two forms sum `A^T A` in
/// different orders; the measured worst is about `4e-10`.
fn assert_same(a: &[nac_spd::Vec10], b: &[nac_spd::Vec10]) {
    let worst = a.iter().zip(b).map(|(p, q)| (p - q).norm() / q.norm().max(1.0)).fold(0.0, f64::max);
    assert!(worst <= 1e-9, "worst relative difference {worst:e}");
}

#[test]
fn statistics_refuse_bad_input_naming_the_value() {
    let mut s = Statistics::new(10);
    let e = s.add(&[0.0; 7], &[0.0; 1], 1.0).unwrap_err();
    assert!(e.to_string().contains("sample matrix length"), "{e}");
    let e = s.add(&[0.0; 10], &[0.0], f64::NAN).unwrap_err();
    assert!(e.to_string().contains("sample weight"), "{e}");
    let mut a = [0.0; 10];
    a[3] = f64::INFINITY;
    let e = s.add(&a, &[0.0], 1.0).unwrap_err();
    assert!(e.to_string().contains("inf"), "{e}");
    assert!(s.forget(1.5).unwrap_err().to_string().contains("1.5"));
    let prior = truth_params(&wam());
    let e = identify_from_statistics(&s, &prior[6..], None, &IdentifyOptions::default()).unwrap_err();
    assert!(e.to_string().contains("total weight"), "{e}");
}
