//! Closed-loop properties of the controllers and adaptation laws on the WAM.

use nac_control::*;
use nac_multibody::{Data, Model, crba, slotine_li_regressor};
use nac_spd::{Vec10, pullback_metric};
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

fn controller(law: ControlLaw, adapt: AdaptationLaw, inv_gamma: f64, estimate: Model) -> AdaptiveController {
    controller_at(law, adapt, inv_gamma, estimate, 1e-3)
}

fn controller_at(
    law: ControlLaw,
    adapt: AdaptationLaw,
    inv_gamma: f64,
    estimate: Model,
    dt: f64,
) -> AdaptiveController {
    let adaptation = Adaptation::new(adapt, inv_gamma, &estimate, &all_links()).unwrap();
    AdaptiveController::new(law, adaptation, estimate, dt).unwrap()
}

fn act_gains() -> ControlLaw {
    ControlLaw::ComputedTorque(ComputedTorqueGains { kp: vec![100.0; 7], kv: vec![20.0; 7], q_weights: None })
}

fn run(
    law: ControlLaw,
    adapt: AdaptationLaw,
    inv_gamma: f64,
    estimate: Model,
    rounds: usize,
    cfg: &SimConfig,
) -> SimOutcome {
    let truth = wam();
    let mut c = controller(law, adapt, inv_gamma, estimate);
    let mut plant = Plant::new(truth, cfg.integrator);
    simulate(&mut plant, &mut c, &Reference::uniform(7, 0.8, 5.0, rounds), cfg).unwrap()
}

#[test]
fn true_parameters_without_adaptation_track_at_integration_error_level() {
    // With the true model the only error source is discretisation: the torque
    // is held for a control period (zero-order hold) and the plant is integrated.
    for integrator in [Integrator::SemiImplicitEuler, Integrator::Rk4] {
        let cfg = SimConfig { integrator, ..SimConfig::default() };
        let slow = run(ControlLaw::paper(), AdaptationLaw::NoAdaptation, 0.0, wam(), 1, &cfg);
        assert_eq!(slow.termination, Termination::Completed);
        assert!(slow.metrics.rms_deg < 0.05, "{}: {}", integrator.name(), slow.metrics.rms_deg);
        assert_eq!(slow.metrics.final_divergence, 0.0);
        // Ten times faster control shrinks it: it is the hold, not the model.
        let fast_cfg = SimConfig { integrator, plant_rate: 10_000.0, control_rate: 10_000.0, ..SimConfig::default() };
        let truth = wam();
        let adaptation = Adaptation::new(AdaptationLaw::NoAdaptation, 0.0, &truth, &all_links()).unwrap();
        let mut c = AdaptiveController::new(ControlLaw::paper(), adaptation, truth.clone(), 1e-4).unwrap();
        let mut plant = Plant::new(truth, integrator);
        let fast = simulate(&mut plant, &mut c, &Reference::uniform(7, 0.8, 5.0, 1), &fast_cfg).unwrap();
        assert!(
            fast.metrics.rms_deg < 0.2 * slow.metrics.rms_deg,
            "{} vs {}",
            fast.metrics.rms_deg,
            slow.metrics.rms_deg
        );
    }
    // And a wrong model does much worse, so the bound above is meaningful.
    let out =
        run(ControlLaw::paper(), AdaptationLaw::NoAdaptation, 0.0, noisy(&wam(), 0.2, 1), 1, &SimConfig::default());
    assert!(out.metrics.rms_deg > 0.2, "{}", out.metrics.rms_deg);
}

/// Runs a manual closed loop from `(q0, qd0)`, controller and RK4 plant both
/// at 10 kHz (so the zero-order hold is negligible), and returns the tracking
/// errors every millisecond.
fn manual_loop(c: &mut AdaptiveController, q0: &[f64], qd0: &[f64], reference: &Reference, ms: usize) -> Vec<Vec<f64>> {
    let mut plant = Plant::new(wam(), Integrator::Rk4);
    plant.reset(q0, qd0).unwrap();
    let mut desired = Desired::zeros(7);
    let mut held = vec![0.0; 7];
    let mut errors = Vec::new();
    for k in 0..10 * ms {
        let t = k as f64 * 1e-4;
        reference.eval(t, &mut desired);
        if k % 10 == 0 {
            errors.push(plant.q().iter().zip(&desired.q).map(|(q, d)| q - d).collect());
        }
        let qdd = plant.acceleration(&held).unwrap().to_vec();
        let (q, qd) = (plant.q().to_vec(), plant.qd().to_vec());
        held.copy_from_slice(c.tick(&q, &qd, &qdd, &desired).unwrap());
        plant.step(&held, 1e-4).unwrap();
    }
    errors
}

#[test]
fn known_parameters_give_the_designed_linear_error_dynamics() {
    let reference = Reference::uniform(7, 0.8, 5.0, 1);
    let delta: Vec<f64> = (0..7).map(|i| 0.05 * (1.0 + i as f64) / 7.0).collect();
    let mut d0 = Desired::zeros(7);
    reference.eval(0.0, &mut d0);
    // Slotine-Li, Remark 1, r(0) = 0: q_tilde(t) = q_tilde(0) exp(-lambda t).
    let lambda = 10.0;
    let q0: Vec<f64> = d0.q.iter().zip(&delta).map(|(q, d)| q + d).collect();
    let qd0: Vec<f64> = d0.qd.iter().zip(&delta).map(|(v, d)| v - lambda * d).collect();
    let mut c = controller_at(ControlLaw::paper(), AdaptationLaw::NoAdaptation, 0.0, wam(), 1e-4);
    let errs = manual_loop(&mut c, &q0, &qd0, &reference, 500);
    for k in [100, 250, 499] {
        let t = k as f64 * 1e-3;
        for i in 0..7 {
            let expected = delta[i] * (-lambda * t).exp();
            assert!(
                (errs[k][i] - expected).abs() < 2e-3 * delta[i],
                "SL joint {i} t {t}: {} vs {expected}",
                errs[k][i]
            );
        }
    }
    // Computed torque, Kp = 100, Kv = 20 (critically damped, w = 10):
    // e(t) = e0 (1 + w t) exp(-w t) from e(0) = e0, edot(0) = 0.
    let qd0 = d0.qd.clone();
    let mut c = controller_at(act_gains(), AdaptationLaw::NoAdaptation, 0.0, wam(), 1e-4);
    let errs = manual_loop(&mut c, &q0, &qd0, &reference, 500);
    for k in [100, 250, 499] {
        let t = k as f64 * 1e-3;
        for i in 0..7 {
            let expected = delta[i] * (1.0 + 10.0 * t) * (-10.0 * t).exp();
            assert!(
                (errs[k][i] - expected).abs() < 2e-3 * delta[i],
                "ACT joint {i} t {t}: {} vs {expected}",
                errs[k][i]
            );
        }
    }
}

#[test]
fn lyapunov_function_decreases_along_a_natural_run() {
    // V = 1/2 r^T M(q, Phi) r + gamma sum_i D(P_i || P_hat_i) (eq. 8 with eq. 25).
    let truth = wam();
    let reference = Reference::uniform(7, 0.8, 5.0, 1);
    let mut c =
        controller(ControlLaw::paper(), AdaptationLaw::Natural(NaturalStep::ExactInverse), 1.0, noisy(&truth, 0.4, 3));
    let mut plant = Plant::new(truth.clone(), Integrator::Rk4);
    let mut data = Data::new(&truth);
    let mut desired = Desired::zeros(7);
    reference.eval(0.0, &mut desired);
    plant.reset(&desired.q, &desired.qd).unwrap();
    let zero = vec![0.0; 7];
    let mut values = Vec::new();
    for k in 0..5000 {
        reference.eval(k as f64 * 1e-3, &mut desired);
        let (q, qd) = (plant.q().to_vec(), plant.qd().to_vec());
        c.compute(&q, &qd, &zero, &desired).unwrap();
        let r = c.r().to_vec();
        let m = crba(&truth, &mut data, &q).unwrap();
        let rv = nalgebra::DVector::from_vec(r);
        let vt = 0.5 * rv.dot(&(m * &rv));
        values.push(vt + c.adaptation().lyapunov_value(&truth).unwrap());
        let u = c.tick(&q, &qd, &zero, &desired).unwrap().to_vec();
        for _ in 0..10 {
            plant.step(&u, 1e-4).unwrap();
        }
    }
    let v0 = values[0];
    assert!(v0 > 1.0, "the noisy estimate starts far from the truth: V(0) = {v0}");
    // Non-increasing up to the discretisation (zero-order hold at 1 kHz).
    let mut worst_rise: f64 = 0.0;
    let mut running_min = v0;
    for &v in &values {
        worst_rise = worst_rise.max(v - running_min);
        running_min = running_min.min(v);
    }
    assert!(worst_rise < 1e-3 * v0, "V rose by {worst_rise} (V0 = {v0})");
    assert!(*values.last().unwrap() < v0);
}

#[test]
fn natural_vector_form_equals_eq_27() {
    // One Euler step of eq. 27 in P, mapped back by f^-1, equals
    // phi - h G(phi)^-1 b with the pullback metric (eq. 28).
    let truth = wam();
    let est = noisy(&truth, 0.3, 11);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
    let b: Vec<f64> = (0..70).map(|_| rand::Rng::random_range(&mut rng, -1.0..1.0)).collect();
    let h = 1e-6;
    let mut adapted = est.clone();
    let mut a = Adaptation::new(AdaptationLaw::Natural(NaturalStep::Euler), 1.0, &est, &all_links()).unwrap();
    a.update(&b, h, &mut adapted).unwrap();
    for i in 0..7 {
        let phi = *est.link_params(i);
        let bi = Vec10::from_column_slice(&b[10 * i..10 * i + 10]);
        let g = pullback_metric(&phi).unwrap();
        // Solve G x = b by Cholesky; compare the steps.
        let x = g.cholesky().unwrap().solve(&bi);
        let step_vector = (phi - adapted.link_params(i)) / h;
        let err = (step_vector - x).norm() / x.norm();
        assert!(err < 1e-5, "link {i}: relative difference {err}");
    }
}

#[test]
fn natural_law_keeps_estimates_consistent_at_the_paper_settings() {
    for seed in [1, 2, 3] {
        let cfg = SimConfig { record_every: Some(50), ..SimConfig::default() };
        let out = run(
            ControlLaw::paper(),
            AdaptationLaw::Natural(NaturalStep::Euler),
            1.0,
            noisy(&wam(), 0.4, seed),
            4,
            &cfg,
        );
        assert_eq!(out.termination, Termination::Completed);
        assert_eq!(out.metrics.frac_inconsistent, 0.0, "seed {seed}");
        let rec = out.record.unwrap();
        let min = rec.consistency.iter().copied().fold(f64::INFINITY, f64::min);
        assert!(min > 0.0, "seed {seed}: smallest relative eigenvalue {min}");
        assert!(out.metrics.final_divergence.is_finite());
    }
}

#[test]
fn huge_gain_euler_leaves_the_cone_but_the_retraction_does_not() {
    // One adaptation step from a real tick's b with a gain far above the paper's.
    let truth = wam();
    let est = noisy(&truth, 0.4, 5);
    let mut c = controller(ControlLaw::paper(), AdaptationLaw::NoAdaptation, 0.0, est.clone());
    let reference = Reference::uniform(7, 0.8, 5.0, 1);
    let mut d = Desired::zeros(7);
    reference.eval(1.0, &mut d);
    let q: Vec<f64> = d.q.iter().map(|x| x + 0.05).collect();
    c.compute(&q, &d.qd, &[0.0; 7], &d).unwrap();
    let b = c.b().to_vec();
    for inv_gamma in [1e3, 1e4] {
        let mut euler_est = est.clone();
        let mut euler =
            Adaptation::new(AdaptationLaw::Natural(NaturalStep::Euler), inv_gamma, &est, &all_links()).unwrap();
        euler.update(&b, 1e-3, &mut euler_est).unwrap();
        let mut retr_est = est.clone();
        let mut retr =
            Adaptation::new(AdaptationLaw::Natural(NaturalStep::Retraction), inv_gamma, &est, &all_links()).unwrap();
        retr.update(&b, 1e-3, &mut retr_est).unwrap();
        assert!(retr.all_consistent(), "1/gamma = {inv_gamma}");
        for i in 0..7 {
            assert!(nac_spd::is_consistent(retr_est.link_params(i)));
        }
        if inv_gamma >= 1e4 {
            assert!(!euler.all_consistent(), "1/gamma = {inv_gamma}: Euler stayed consistent");
        }
    }
    // At the paper's gain both stay consistent over a whole run (see the test above);
    // far above it the closed loop itself goes unstable, whichever step is used.
}

#[test]
fn every_controller_runs_every_law_on_the_wam() {
    let est = noisy(&wam(), 0.2, 8);
    // Constant diagonal K = lambda diag(M(0)): the wrist inertias are tiny, and
    // larger constant gains there are unstable under a 1 kHz zero-order hold.
    let mut data = Data::new(&est);
    let m0 = crba(&est, &mut data, &[0.0; 7]).unwrap().clone();
    let k: Vec<f64> = (0..7).map(|i| 10.0 * m0[(i, i)]).collect();
    let controllers = [
        ControlLaw::paper(),
        ControlLaw::SlotineLi(SlotineLiGains::Diagonal { k, lambda: vec![10.0; 7] }),
        act_gains(),
    ];
    for law in controllers {
        let mut none_rms = 0.0;
        for adapt in AdaptationLaw::PAPER {
            let out = run(law.clone(), adapt, adapt.paper_inv_gamma(), est.clone(), 1, &SimConfig::default());
            if matches!(law, ControlLaw::ComputedTorque(_)) && adapt == AdaptationLaw::Euclidean {
                // The Euclidean law drives the wrist inertias of M_hat indefinite within
                // milliseconds under computed torque (whose b carries M_hat^-1); the
                // controller must stop with the typed error, not produce NaN.
                match &out.termination {
                    Termination::Completed => {}
                    Termination::Diverged { reason, .. } => {
                        assert!(reason.contains("estimated mass matrix"), "{reason}");
                        continue;
                    }
                }
            }
            assert_eq!(out.termination, Termination::Completed, "{} / {}", law.name(), adapt.name());
            let m = &out.metrics;
            assert!(m.rms_deg.is_finite() && m.max_torque.is_finite() && m.max_torque > 0.0);
            if adapt == AdaptationLaw::NoAdaptation {
                none_rms = m.rms_deg;
            } else if adapt != AdaptationLaw::Euclidean {
                // The geometric laws must improve on no adaptation with either controller.
                assert!(m.rms_deg < none_rms, "{} / {}: {} vs {}", law.name(), adapt.name(), m.rms_deg, none_rms);
            }
        }
    }
}

#[test]
fn b_is_the_regressor_transpose_times_r() {
    let truth = wam();
    let est = noisy(&truth, 0.2, 2);
    let mut c = controller(ControlLaw::paper(), AdaptationLaw::NoAdaptation, 0.0, est.clone());
    let reference = Reference::uniform(7, 0.8, 5.0, 1);
    let mut d = Desired::zeros(7);
    reference.eval(1.3, &mut d);
    let q: Vec<f64> = d.q.iter().map(|x| x + 0.02).collect();
    let qd: Vec<f64> = d.qd.iter().map(|x| x - 0.03).collect();
    c.compute(&q, &qd, &[0.0; 7], &d).unwrap();
    let lambda = 10.0;
    let e: Vec<f64> = q.iter().zip(&d.q).map(|(a, b)| a - b).collect();
    let ed: Vec<f64> = qd.iter().zip(&d.qd).map(|(a, b)| a - b).collect();
    let v: Vec<f64> = (0..7).map(|i| d.qd[i] - lambda * e[i]).collect();
    let r: Vec<f64> = (0..7).map(|i| ed[i] + lambda * e[i]).collect();
    let a: Vec<f64> = (0..7).map(|i| d.qdd[i] - lambda * ed[i] - lambda * r[i]).collect();
    let mut data = Data::new(&est);
    let y = slotine_li_regressor(&est, &mut data, &q, &qd, &v, &a).unwrap().clone();
    let b = y.transpose() * nalgebra::DVector::from_vec(r.clone());
    let diff = b.iter().zip(c.b()).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    assert!(diff < 1e-9 * (1.0 + b.amax()), "{diff}");
    let u = &y * nalgebra::DVector::from_vec(est.params());
    assert!(u.iter().zip(c.torque()).all(|(x, y)| (x - y).abs() < 1e-9 * (1.0 + x.abs())));
    assert_eq!(c.r(), &r[..]);
}

#[test]
fn computed_torque_reports_a_singular_estimated_mass_matrix() {
    let mut est = wam();
    let mut bad = *est.link_params(0);
    bad[6] = -5.0; // I_zz of the first link: joint 1 then has negative inertia
    est.set_link_params(0, &bad);
    let adaptation = Adaptation::new(AdaptationLaw::Euclidean, 5e-5, &est, &all_links()).unwrap();
    let mut c = AdaptiveController::new(act_gains(), adaptation, est, 1e-3).unwrap();
    let d = Desired::zeros(7);
    let err = c.tick(&[0.0; 7], &[0.0; 7], &[0.0; 7], &d).unwrap_err();
    assert!(matches!(err, ControlError::EstimatedMassMatrixSingular { .. }), "{err:?}");
    assert!(err.to_string().contains("not positive-definite"));
}

#[test]
fn a_diverging_run_is_reported_with_finite_metrics() {
    let out = run(ControlLaw::paper(), AdaptationLaw::Euclidean, 50.0, noisy(&wam(), 0.4, 9), 1, &SimConfig::default());
    let Termination::Diverged { t, reason } = &out.termination else { panic!("expected divergence, got {out:?}") };
    assert!(*t < 5.0 && !reason.is_empty());
    let m = &out.metrics;
    for x in
        [m.rms_deg, m.rms_last_round_deg, m.frac_inconsistent, m.max_torque, m.final_divergence, m.final_param_error]
    {
        assert!(!x.is_nan(), "{m:?}");
    }
    assert!(m.frac_inconsistent <= 1.0);
    // The retraction far above its gain blows the estimate up: still no NaN anywhere.
    for seed in [1, 2] {
        let out = run(
            ControlLaw::paper(),
            AdaptationLaw::Natural(NaturalStep::Retraction),
            1e3,
            noisy(&wam(), 0.2, seed),
            1,
            &SimConfig::default(),
        );
        assert!(out.termination.diverged(), "{:?}", out.termination);
        let m = &out.metrics;
        for x in [
            m.rms_deg,
            m.rms_last_round_deg,
            m.frac_inconsistent,
            m.max_torque,
            m.final_divergence,
            m.final_param_error,
        ] {
            assert!(!x.is_nan(), "{m:?}");
        }
        assert!(m.frac_inconsistent <= 1.0 && m.ticks > 0);
    }
}

#[test]
fn natural_law_rejects_an_inconsistent_initial_estimate() {
    let mut est = wam();
    let mut bad = *est.link_params(2);
    bad[0] = -1.0;
    est.set_link_params(2, &bad);
    let err = Adaptation::new(AdaptationLaw::Natural(NaturalStep::Euler), 1.0, &est, &all_links()).unwrap_err();
    assert!(err.to_string().contains("upper_arm_link"), "{err}");
    assert!(Adaptation::new(AdaptationLaw::Euclidean, 1.0, &est, &all_links()).is_ok());
    assert!(Adaptation::new(AdaptationLaw::Euclidean, -1.0, &est, &all_links()).is_err());
    assert!(Adaptation::new(AdaptationLaw::Euclidean, 1.0, &est, &[9]).is_err());
}

#[test]
fn bad_simulation_settings_are_refused() {
    let truth = wam();
    let mut c = controller(ControlLaw::paper(), AdaptationLaw::NoAdaptation, 0.0, truth.clone());
    let mut plant = Plant::new(truth, Integrator::Rk4);
    let r = Reference::uniform(7, 0.8, 5.0, 1);
    let cfg = SimConfig { plant_rate: 1500.0, ..SimConfig::default() };
    let e = simulate(&mut plant, &mut c, &r, &cfg).unwrap_err().to_string();
    assert!(e.contains("integer multiple"), "{e}");
    let e = simulate(&mut plant, &mut c, &Reference::uniform(6, 0.8, 5.0, 1), &SimConfig::default()).unwrap_err();
    assert!(e.to_string().contains("joints"), "{e}");
}

/// A truth model of another joint count is refused with a typed error by
/// every measure of the estimate against it and by `simulate`, in both
/// directions (a smaller truth used to index out of bounds, a larger one to
/// give a number for the wrong bodies).
#[test]
fn a_truth_model_of_another_joint_count_is_refused() {
    let ur5 = Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/ur5.urdf")).unwrap();
    let wam = wam();
    let cases = [(&wam, &ur5, all_links()), (&wam, &ur5, vec![6]), (&ur5, &wam, (0..6).collect())];
    for (estimate, truth, links) in cases {
        for law in [AdaptationLaw::Euclidean, AdaptationLaw::ConstPullback, AdaptationLaw::Natural(NaturalStep::Euler)]
        {
            let a = Adaptation::new(law, 1.0, estimate, &links).unwrap();
            let mismatch = ControlError::TruthMismatch { truth: truth.nv(), estimate: estimate.nv() };
            assert_eq!(a.divergence_to(truth), Err(mismatch.clone()));
            assert_eq!(a.param_error_norm(truth), Err(mismatch.clone()));
            assert_eq!(a.lyapunov_value(truth), Err(mismatch.clone()));
            assert_eq!(a.check_truth(truth), Err(mismatch.clone()));
            // Against its own mechanism every measure is a number.
            assert_eq!(a.divergence_to(estimate), Ok(0.0));
            assert_eq!(a.param_error_norm(estimate), Ok(0.0));
            assert!(a.lyapunov_value(estimate).is_ok());
            let mut c = AdaptiveController::new(ControlLaw::paper(), a, estimate.clone(), 1e-3).unwrap();
            let mut plant = Plant::new(truth.clone(), Integrator::SemiImplicitEuler);
            let reference = Reference::uniform(truth.nv(), 0.1, 5.0, 1);
            let e = simulate(&mut plant, &mut c, &reference, &SimConfig::default()).unwrap_err();
            assert_eq!(e, mismatch);
            assert!(e.to_string().contains(&format!("has {} joints", truth.nv())), "{e}");
            // An adaptation set up on one robot cannot drive a controller
            // whose estimate is the other (its first tick indexed out of
            // bounds).
            let a = Adaptation::new(law, 1.0, estimate, &links).unwrap();
            let e = AdaptiveController::new(ControlLaw::paper(), a.clone(), truth.clone(), 1e-3).unwrap_err();
            assert_eq!(e, ControlError::EstimateMismatch { adaptation: estimate.nv(), estimate: truth.nv() });
            let settings = IndirectSettings::default();
            let e = Indirect::new(truth, &a, settings, 1e-3, None).unwrap_err();
            assert_eq!(e, ControlError::EstimateMismatch { adaptation: estimate.nv(), estimate: truth.nv() });
        }
    }
}

#[test]
fn payload_least_squares_baseline_recovers_the_last_link() {
    let mut truth = wam();
    let payload = Payload {
        name: "Ellipsoid2".into(),
        shape: nac_spd::Shape::Ellipsoid { semi_axes: [0.1375, 0.2165, 0.1082] },
        mass: 3.0,
        pose: nac_spatial::Se3::from_translation(nac_spatial::Vec3::new(0.05, 0.04, 0.03)),
        frame: "tool_plate_link".into(),
    };
    payload.attach_to(&mut truth).unwrap();
    let mut est = truth.clone();
    let guess = Payload {
        name: "guess".into(),
        shape: nac_spd::Shape::Sphere { radius: 0.1 },
        mass: 1.0,
        pose: nac_spatial::Se3::from_translation(nac_spatial::Vec3::new(0.0, 0.0, 0.1)),
        frame: "tool_plate_link".into(),
    };
    est.set_link_params(6, wam().link_params(6));
    guess.attach_to(&mut est).unwrap();
    let adaptation = Adaptation::new(AdaptationLaw::Natural(NaturalStep::Euler), 1.0, &est, &[6]).unwrap();
    let mut c = AdaptiveController::new(ControlLaw::paper(), adaptation, est, 1e-3).unwrap();
    let mut plant = Plant::new(truth.clone(), Integrator::Rk4);
    let cfg = SimConfig { record_every: Some(20), ..SimConfig::default() };
    let out = simulate(&mut plant, &mut c, &Reference::uniform(7, 0.8, 5.0, 1), &cfg).unwrap();
    assert_eq!(out.termination, Termination::Completed);
    let fit = fit_least_squares(&truth, &[6], out.record.as_ref().unwrap()).unwrap();
    assert_eq!(fit.rank, 10);
    assert!(fit.consistency[0] > 0.0);
    assert!(fit.divergence < 1e-4, "{fit:?}");
    assert!(fit.residual_rms < 1e-6);
}
