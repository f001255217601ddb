//! Closed-loop properties of the composite laws on the WAM: the prediction
//! error vanishes for the true parameters, the Lyapunov function with the
//! composite term is non-increasing, and the natural composite law keeps
//! every estimate consistent.

use nac_control::*;
use nac_multibody::{Data, Model, crba};
use rand::SeedableRng;

fn wam() -> Model {
    Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/wam7.urdf")).unwrap()
}

fn all_links() -> Vec<usize> {
    (0..7).collect()
}

fn noisy(truth: &Model, sigma: f64, seed: u64) -> Model {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    perturbed_estimate(truth, &all_links(), sigma, &mut rng).0
}

fn composite(law: AdaptationLaw, inv_gamma: f64, kappa: f64, estimate: Model) -> AdaptiveController {
    let adaptation = Adaptation::new(law, inv_gamma, &estimate, &all_links()).unwrap();
    AdaptiveController::new(ControlLaw::paper(), adaptation, estimate, 1e-3)
        .unwrap()
        .with_composite(kappa, 20.0)
        .unwrap()
}

/// Runs 1 kHz control on an RK4 plant at 10 kHz for `ms` ticks, calling
/// `each(controller, q, qd)` before every tick.
fn run(c: &mut AdaptiveController, ms: usize, mut each: impl FnMut(&mut AdaptiveController, &[f64], &[f64])) {
    let truth = wam();
    let reference = Reference::uniform(7, 0.8, 5.0, 1);
    let mut plant = Plant::new(truth, Integrator::Rk4);
    let mut desired = Desired::zeros(7);
    reference.eval(0.0, &mut desired);
    plant.reset(&desired.q, &desired.qd).unwrap();
    let zero = vec![0.0; 7];
    for k in 0..ms {
        reference.eval(k as f64 * 1e-3, &mut desired);
        let (q, qd) = (plant.q().to_vec(), plant.qd().to_vec());
        c.compute(&q, &qd, &zero, &desired).unwrap();
        each(c, &q, &qd);
        let u = c.tick(&q, &qd, &zero, &desired).unwrap().to_vec();
        for _ in 0..10 {
            plant.step(&u, 1e-4).unwrap();
        }
    }
}

#[test]
fn prediction_error_of_the_true_parameters_is_at_the_discretisation_level() {
    // With Phi_hat = Phi, e = W Phi - tau_f is the filter's O(h^2) residual:
    // this checks the timing (the torque held over the interval just ended).
    let truth = wam();
    let mut c = composite(AdaptationLaw::NoAdaptation, 0.0, 1.0, truth);
    let (mut worst, mut largest) = (0.0f64, 0.0f64);
    let mut k = 0;
    run(&mut c, 2000, |_, _, _| {});
    // The state after the run: the last tick's e and tau_f.
    let comp = c.composite().unwrap();
    worst = worst.max(comp.prediction_error().iter().fold(0.0, |m, x| m.max(x.abs())));
    largest = largest.max(comp.filter().tau_f().iter().fold(0.0, |m, x| m.max(x.abs())));
    assert!(largest > 1.0, "tau_f {largest}");
    assert!(worst < 1e-5 * largest, "e {worst} vs tau_f {largest}");
    // And along the run.
    let truth = wam();
    let mut c = composite(AdaptationLaw::NoAdaptation, 0.0, 1.0, truth);
    run(&mut c, 1500, |c, _, _| {
        k += 1;
        if let Some(comp) = c.composite()
            && k > 100
        {
            let e = comp.prediction_error().iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let t = comp.filter().tau_f().iter().fold(0.0f64, |m, x| m.max(x.abs()));
            assert!(e < 1e-5 * t.max(1.0), "tick {k}: e {e}, tau_f {t}");
        }
    });
    // A wrong estimate predicts wrongly: e measures Phi_tilde.
    let mut c = composite(AdaptationLaw::NoAdaptation, 0.0, 1.0, noisy(&wam(), 0.3, 5));
    run(&mut c, 1000, |_, _, _| {});
    let e = c.composite().unwrap().prediction_error().iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(e > 1e-2, "e {e}");
}

/// `V = 1/2 r^T M(q, Phi) r + V_p` along a composite run; returns the values.
fn lyapunov_values(law: AdaptationLaw, inv_gamma: f64, kappa: f64, ms: usize) -> Vec<f64> {
    let truth = wam();
    let mut data = Data::new(&truth);
    let mut c = composite(law, inv_gamma, kappa, noisy(&truth, 0.4, 3));
    let mut values = Vec::new();
    run(&mut c, ms, |c, q, _| {
        let r = nalgebra::DVector::from_column_slice(c.r());
        let m = crba(&truth, &mut data, q).unwrap();
        values.push(0.5 * r.dot(&(m * &r)) + c.adaptation().lyapunov_value(&truth).unwrap());
    });
    values
}

fn worst_rise(values: &[f64]) -> f64 {
    let mut worst: f64 = 0.0;
    let mut running_min = values[0];
    for &v in values {
        worst = worst.max(v - running_min);
        running_min = running_min.min(v);
    }
    worst
}

#[test]
fn lyapunov_function_with_the_composite_term_is_non_increasing() {
    for (law, inv_gamma, kappa) in [
        (AdaptationLaw::Natural(NaturalStep::Euler), 1.0, 0.05),
        (AdaptationLaw::Natural(NaturalStep::Euler), 1.0, 1.0),
        (AdaptationLaw::Natural(NaturalStep::ExactInverse), 1.0, 0.05),
        (AdaptationLaw::Natural(NaturalStep::Retraction), 1.0, 0.05),
        (AdaptationLaw::Euclidean, 5e-5, 0.05),
        (AdaptationLaw::ConstPullback, 1.0, 0.05),
    ] {
        let direct = lyapunov_values(law, inv_gamma, 0.0, 3000);
        let values = lyapunov_values(law, inv_gamma, kappa, 3000);
        let v0 = values[0];
        assert!(v0 > 1.0, "{}: V(0) = {v0}", law.name());
        let rise = worst_rise(&values);
        assert!(rise < 1e-3 * v0, "composite {} (kappa {kappa}): V rose by {rise} (V0 = {v0})", law.name());
        // The composite term -kappa |W Phi_tilde|^2 makes V fall further.
        let (vc, vd) = (*values.last().unwrap(), *direct.last().unwrap());
        assert!(vc < vd, "composite {} (kappa {kappa}): V(3 s) = {vc}, direct {vd}", law.name());
    }
}

/// Runs the composite `law` (gain 1, composite weight `kappa`) for 3 s from
/// a far guess and asserts that every link's estimate stays consistent at
/// every tick and ends with a positive margin.
fn assert_stays_consistent(law: AdaptationLaw, kappa: f64) {
    let truth = wam();
    let mut c = composite(law, 1.0, kappa, noisy(&truth, 0.4, 9));
    let mut ticks = 0;
    run(&mut c, 3000, |c, _, _| {
        assert!(c.adaptation().all_consistent(), "{} tick {ticks}", law.name());
        ticks += 1;
    });
    assert!(c.adaptation().all_consistent());
    let mut margins = vec![0.0; 7];
    c.adaptation().consistency_margins(&mut margins);
    assert!(margins.iter().all(|&m| m > 0.0), "{}: {margins:?}", law.name());
}

#[test]
fn natural_composite_law_keeps_every_estimate_consistent_at_high_gain() {
    // The retraction stays in the cone at any gain; the composite term is
    // only another b.
    assert_stays_consistent(AdaptationLaw::Natural(NaturalStep::Retraction), 5.0);
}

#[test]
fn natural_composite_euler_step_keeps_every_estimate_consistent_at_the_bad_prior_gains() {
    // The explicit Euler step is what `bad-prior` and the tick benchmark
    // use: it is not guaranteed to stay in the cone at any gain, so check it
    // at the gains it is used with (gamma = 1, kappa = 1), from a far guess.
    assert_stays_consistent(AdaptationLaw::Natural(NaturalStep::Euler), 1.0);
}

#[test]
fn composite_names_parse_to_their_base_law() {
    assert_eq!(composite_law_from_name("composite-natural"), Some(AdaptationLaw::Natural(NaturalStep::Euler)));
    assert_eq!(
        composite_law_from_name("composite-natural-retraction"),
        Some(AdaptationLaw::Natural(NaturalStep::Retraction))
    );
    assert_eq!(composite_law_from_name("composite-euclidean"), Some(AdaptationLaw::Euclidean));
    assert_eq!(composite_law_from_name("composite-const-pullback"), Some(AdaptationLaw::ConstPullback));
    assert_eq!(composite_law_from_name("composite-no-adaptation"), None);
    assert_eq!(composite_law_from_name("natural"), None);
    assert_eq!(composite_law_from_name("composite-nonsense"), None);
    let est = wam();
    let a = Adaptation::new(AdaptationLaw::Euclidean, 1.0, &est, &all_links()).unwrap();
    let c = AdaptiveController::new(ControlLaw::paper(), a, est, 1e-3).unwrap();
    assert!(matches!(c.with_composite(-1.0, 10.0), Err(ControlError::InvalidSetting { .. })));
}
