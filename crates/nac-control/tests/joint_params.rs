//! Joint armature and friction in closed loop: the Lyapunov function with
//! the joint-parameter divergence, positivity under the natural law at high
//! gain, the plant's friction, saturation, sensing and delay.

use nac_control::*;
use nac_multibody::{Data, JointParams, Model, SignFunction, crba};
use rand::SeedableRng;

fn wam() -> Model {
    Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/wam7.urdf")).unwrap()
}

/// Rotor inertias reflected to the joints (OpenRAVE `wam7.kinbody.xml`,
/// `rotorinertia`), the viscous damping of the jhu-lcsr WAM model, and
/// Coulomb levels of a few per cent of each joint's torque limit.
const ARMATURE: [f64; 7] = [0.201, 0.182, 0.067, 0.034, 0.0033224, 0.0033224, 0.000466939];
const VISCOUS: [f64; 7] = [0.9, 0.25, 0.75, 0.4, 0.25, 0.05, 0.05];
const COULOMB: [f64; 7] = [1.5, 1.5, 1.0, 0.7, 0.2, 0.2, 0.05];

fn with_joints(mut m: Model, ia: &[f64; 7], fv: &[f64; 7], fc: &[f64; 7]) -> Model {
    for j in 0..7 {
        m.set_joint_params(j, JointParams { armature: ia[j], viscous: fv[j], coulomb: fc[j] }).unwrap();
    }
    m
}

fn noisy(truth: &Model, sigma: f64, seed: u64) -> Model {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    perturbed_estimate(truth, &(0..7).collect::<Vec<_>>(), sigma, &mut rng).0
}

fn controller(
    law: AdaptationLaw,
    inv_gamma: f64,
    estimate: Model,
    which: JointParamSelection,
    joint_inv_gamma: Option<f64>,
) -> AdaptiveController {
    let links: Vec<usize> = (0..7).collect();
    let adaptation = Adaptation::new(law, inv_gamma, &estimate, &links)
        .unwrap()
        .with_joints(&links, which, &estimate, joint_inv_gamma)
        .unwrap();
    AdaptiveController::new(ControlLaw::paper(), adaptation, estimate, 1e-3).unwrap()
}

#[test]
fn lyapunov_function_with_joint_divergence_decreases_with_armature_and_viscous_friction_adapted() {
    // V = 1/2 r^T M(q) r + gamma sum_i D(P_i || P_hat_i) + gamma sum_j D(theta_j || theta_hat_j),
    // M with the true armature; the plant has armature and viscous friction
    // only, which the regressor parametrises exactly.
    let truth = with_joints(wam(), &ARMATURE, &VISCOUS, &[0.0; 7]);
    let mut est = noisy(&truth, 0.4, 3);
    let half = |v: &[f64; 7]| v.map(|x| 0.5 * x);
    est = with_joints(est, &half(&ARMATURE), &half(&VISCOUS), &[0.0; 7]);
    let which = JointParamSelection { armature: true, viscous: true, coulomb: false };
    let mut c = controller(AdaptationLaw::Natural(NaturalStep::ExactInverse), 1.0, est, which, None);
    let reference = Reference::uniform(7, 0.8, 5.0, 1);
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
        let rv = nalgebra::DVector::from_vec(c.r().to_vec());
        let m = crba(&truth, &mut data, &q).unwrap();
        values.push(0.5 * rv.dot(&(m * &rv)) + c.adaptation().lyapunov_value(&truth).unwrap());
        let u = c.tick(&q, &qd, &zero, &desired).unwrap().to_vec();
        for _ in 0..10 {
            plant.step(&u, 1e-4).unwrap();
        }
    }
    let v0 = values[0];
    // The joint terms are in V(0): D(theta || theta / 2) = 1 - ln 2 for each
    // of the 14 adapted joint parameters.
    let links_only = {
        let links: Vec<usize> = (0..7).collect();
        let a = Adaptation::new(AdaptationLaw::Natural(NaturalStep::ExactInverse), 1.0, &noisy(&truth, 0.4, 3), &links)
            .unwrap();
        a.lyapunov_value(&truth).unwrap()
    };
    let joint_part = 14.0 * (1.0 - 2f64.ln());
    assert!((v0 - links_only - joint_part).abs() < 1e-9 * v0, "V(0) = {v0}, links {links_only}");
    let mut worst_rise: f64 = 0.0;
    let mut running_min = v0;
    for &v in &values {
        worst_rise = worst_rise.max(v - running_min);
        running_min = running_min.min(v);
    }
    assert!(worst_rise < 1e-3 * v0, "V rose by {worst_rise} (V0 = {v0})");
    assert!(*values.last().unwrap() < 0.95 * v0, "V(5 s) = {} of V0 = {v0}", values.last().unwrap());
    let min = c.adaptation().min_joint_param().unwrap();
    assert!(min > 0.0, "natural law kept every joint parameter positive: {min}");
}

#[test]
fn retraction_keeps_joint_parameters_positive_over_1e5_ticks_at_100_times_the_gain() {
    // Closed loop for 100 s (1e5 ticks): links at the paper's 1/gamma = 1,
    // all three parameters of every joint at 100 times it, retraction step,
    // from guesses at half the truth. The plant's friction law uses the
    // controller's smooth sign, so the regressor is exact (with a mismatched
    // law b has a bias, and the continuous law itself can then escape to
    // infinity in finite time at such gains; positivity is never lost).
    let truth = with_joints(wam(), &ARMATURE, &VISCOUS, &COULOMB);
    let half = |v: &[f64; 7]| v.map(|x| 0.5 * x);
    let est = with_joints(noisy(&truth, 0.1, 11), &half(&ARMATURE), &half(&VISCOUS), &half(&COULOMB));
    let law = AdaptationLaw::Natural(NaturalStep::Retraction);
    let mut c = controller(law, 1.0, est, JointParamSelection::ALL, Some(100.0));
    let mut plant = Plant::new(truth.clone(), Integrator::SemiImplicitEuler);
    let sign_velocity = match AdaptiveController::DEFAULT_FRICTION_SIGN {
        SignFunction::Tanh { velocity_scale } => velocity_scale,
        SignFunction::Discontinuous => unreachable!(),
    };
    plant.set_friction(PlantFriction { sign_velocity, ..PlantFriction::default() }).unwrap();
    let reference = Reference::uniform(7, 0.8, 5.0, 20);
    let mut d = Desired::zeros(7);
    reference.eval(0.0, &mut d);
    plant.reset(&d.q, &d.qd).unwrap();
    for k in 0..100_000 {
        reference.eval(k as f64 / 1000.0, &mut d);
        let (q, qd) = (plant.q().to_vec(), plant.qd().to_vec());
        let u = c.tick(&q, &qd, &[0.0; 7], &d).unwrap().to_vec();
        for _ in 0..10 {
            plant.step(&u, 1e-4).unwrap();
        }
        let e = plant.q().iter().zip(&d.q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(e < 0.5, "tick {k}: tracking error {e} rad");
    }
    let min = c.adaptation().min_joint_param().unwrap();
    assert!(min > 0.0, "smallest joint parameter under the retraction {min}");
    for j in 0..7 {
        let p = c.estimate().joint_params(j).to_array();
        assert!(p.iter().all(|x| *x > 0.0 && x.is_finite()), "joint {j}: {p:?}");
    }
}

#[test]
fn euclidean_joint_estimates_can_turn_negative_and_count_as_inconsistent() {
    let truth = with_joints(wam(), &ARMATURE, &VISCOUS, &COULOMB);
    let half = |v: &[f64; 7]| v.map(|x| 0.5 * x);
    let est = with_joints(noisy(&truth, 0.1, 11), &half(&ARMATURE), &half(&VISCOUS), &half(&COULOMB));
    let mut e = controller(AdaptationLaw::Euclidean, 5e-5, est, JointParamSelection::ALL, Some(1.0));
    let mut plant = Plant::new(truth, Integrator::SemiImplicitEuler);
    let out = simulate(&mut plant, &mut e, &Reference::uniform(7, 0.8, 5.0, 2), &SimConfig::default()).unwrap();
    assert!(out.metrics.min_joint_param.unwrap() < 0.0, "{:?}", out.metrics.min_joint_param);
    assert!(out.metrics.frac_inconsistent > 0.0);
}

#[test]
fn adapting_friction_compensates_it() {
    // With friction in the plant, the natural law adapting the joint
    // parameters tracks better in its last round than adapting links only.
    let truth = with_joints(wam(), &ARMATURE, &VISCOUS, &COULOMB);
    let est = noisy(&truth, 0.1, 5);
    let law = AdaptationLaw::Natural(NaturalStep::Euler);
    let reference = Reference::uniform(7, 0.8, 5.0, 3);
    let links: Vec<usize> = (0..7).collect();
    let mut bare = est.clone();
    for j in 0..7 {
        bare.set_joint_params(j, JointParams::ZERO).unwrap();
    }
    let a = Adaptation::new(law, 1.0, &bare, &links).unwrap();
    let mut links_only = AdaptiveController::new(ControlLaw::paper(), a, bare, 1e-3).unwrap();
    let run = |c: &mut AdaptiveController| {
        let mut plant = Plant::new(truth.clone(), Integrator::SemiImplicitEuler);
        simulate(&mut plant, c, &reference, &SimConfig::default()).unwrap()
    };
    let lo = run(&mut links_only);
    let guessed = with_joints(est, &[0.01; 7], &[0.01; 7], &[0.01; 7]);
    let mut both = controller(law, 1.0, guessed, JointParamSelection::ALL, None);
    let jo = run(&mut both);
    assert!(
        jo.metrics.rms_last_round_deg < 0.7 * lo.metrics.rms_last_round_deg,
        "joints adapted {} vs links only {}",
        jo.metrics.rms_last_round_deg,
        lo.metrics.rms_last_round_deg
    );
    // And the armature estimates moved towards the truth.
    for j in 0..4 {
        let a = both.estimate().armature(j);
        assert!(a > 0.01, "joint {j}: armature estimate {a} did not grow from its 0.01 guess");
    }
}

#[test]
fn plant_friction_dissipates_energy_at_the_rate_of_its_power() {
    // No gravity, no torque: d T / dt = -qd . tau_f(qd) < 0.
    let mut truth = with_joints(wam(), &ARMATURE, &VISCOUS, &COULOMB);
    truth.set_gravity(nac_spatial::Vec3::zeros());
    let mut plant = Plant::new(truth, Integrator::Rk4);
    let q0 = [0.1, -0.4, 0.3, 1.2, -0.2, 0.4, 0.1];
    let qd0 = [0.5, -0.3, 0.8, 0.4, -1.0, 0.6, 1.5];
    plant.reset(&q0, &qd0).unwrap();
    let u = [0.0; 7];
    let dt = 1e-4;
    let mut tau_f = [0.0; 7];
    let mut e_prev = plant.energy().unwrap();
    let e0 = e_prev;
    let mut dissipated = 0.0;
    for _ in 0..2000 {
        // Trapezoidal quadrature of the friction power over the step.
        plant.friction_torques(plant.qd(), &mut tau_f);
        let p0: f64 = plant.qd().iter().zip(&tau_f).map(|(v, f)| v * f).sum();
        plant.step(&u, dt).unwrap();
        plant.friction_torques(plant.qd(), &mut tau_f);
        let p1: f64 = plant.qd().iter().zip(&tau_f).map(|(v, f)| v * f).sum();
        dissipated += 0.5 * dt * (p0 + p1);
        let e = plant.energy().unwrap();
        assert!(e <= e_prev + 1e-12, "energy rose: {e_prev} -> {e}");
        e_prev = e;
    }
    assert!(dissipated > 0.05 * e0, "friction dissipated {dissipated} of {e0}");
    assert!((e0 - e_prev - dissipated).abs() < 1e-4 * e0, "balance: lost {} vs dissipated {dissipated}", e0 - e_prev);
}

#[test]
fn plant_friction_follows_its_formula() {
    let f = PlantFriction { sign_velocity: 0.02, stiction_ratio: 1.5, stribeck_velocity: 0.1 };
    for qd in [-2.0, -0.05, 0.0, 0.01, 0.3] {
        let want = 0.4 * qd + 1.2 * (1.0 + 0.5 * (-(qd / 0.1f64).powi(2)).exp()) * (qd / 0.02f64).tanh();
        assert!((f.torque(0.4, 1.2, qd) - want).abs() < 1e-14, "{qd}");
    }
    // At speed it is the Coulomb level; near rest the breakaway level.
    assert!((f.torque(0.0, 1.0, 5.0) - 1.0).abs() < 1e-12);
    let near_rest = f.torque(0.0, 1.0, 0.2) / (0.2f64 / 0.02).tanh();
    assert!((near_rest - (1.0 + 0.5 * (-4f64).exp())).abs() < 1e-12);
    for bad in [
        PlantFriction { sign_velocity: 0.0, ..f },
        PlantFriction { stiction_ratio: 0.5, ..f },
        PlantFriction { stribeck_velocity: f64::NAN, ..f },
    ] {
        assert!(bad.validate().is_err(), "{bad:?}");
    }
    // The default law is gentle enough for the WAM at 10 kHz.
    let mut plant = Plant::new(with_joints(wam(), &ARMATURE, &VISCOUS, &COULOMB), Integrator::SemiImplicitEuler);
    let s = plant.friction_stiffness(1e-4).unwrap();
    assert!(s < 1.0, "stiffness {s}");
}

#[test]
fn plant_friction_shortcuts_give_the_formulas_bits() {
    // `torque` skips the Stribeck exponential when `r_s = 1` and `tanh` where
    // it saturates; over speeds from rest to far past saturation, with and
    // without the Stribeck effect, the bits must be the formula's.
    for f in
        [PlantFriction::default(), PlantFriction { sign_velocity: 0.02, stiction_ratio: 1.5, stribeck_velocity: 0.1 }]
    {
        let formula = |fv: f64, fc: f64, qd: f64| {
            let x = qd / f.stribeck_velocity;
            fv * qd + fc * (1.0 + (f.stiction_ratio - 1.0) * (-x * x).exp()) * (qd / f.sign_velocity).tanh()
        };
        let mut qd = 1e-9;
        while qd < 50.0 {
            for v in [qd, -qd] {
                for (fv, fc) in [(0.9, 0.773), (0.0, 1.606), (0.05, 0.0)] {
                    assert_eq!(f.torque(fv, fc, v).to_bits(), formula(fv, fc, v).to_bits(), "{f:?} at {v:e}");
                }
            }
            qd *= 1.0007;
        }
        for v in [0.0, -0.0, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(f.torque(0.9, 0.773, v).to_bits(), formula(0.9, 0.773, v).to_bits(), "{f:?} at {v:e}");
        }
        assert!(f.torque(0.9, 0.773, f64::NAN).is_nan());
    }
}

#[test]
fn saturation_clips_and_is_counted() {
    let truth = wam();
    let mut plant = Plant::new(truth.clone(), Integrator::SemiImplicitEuler);
    let mut u = [100.0, -200.0, 3.0, -40.0, 0.0, 1.0, -5.0];
    plant.set_torque_limits(Some(&[77.3, 160.6, 95.6, 29.4, 11.6, 11.6, 2.7])).unwrap();
    assert!(plant.saturate(&mut u));
    assert_eq!(u, [77.3, -160.6, 3.0, -29.4, 0.0, 1.0, -2.7]);
    assert!(!plant.saturate(&mut u), "already inside the limits");
    // Bad limits name the joint.
    for bad in [0.0, -1.0, f64::NAN] {
        let mut l = [10.0; 7];
        l[4] = bad;
        let e = plant.set_torque_limits(Some(&l)).unwrap_err().to_string();
        assert!(e.contains(&truth.joint(4).name) && e.contains("torque limit"), "{e}");
    }
    assert!(plant.set_torque_limits(Some(&[1.0; 6])).is_err());
    // A run with tight limits: saturation reported, applied torques bounded.
    plant.set_torque_limits(Some(&[20.0; 7])).unwrap();
    let a = Adaptation::new(AdaptationLaw::NoAdaptation, 0.0, &truth, &[]).unwrap();
    let mut c = AdaptiveController::new(ControlLaw::paper(), a, truth, 1e-3).unwrap();
    let cfg = SimConfig { record_every: Some(1), ..SimConfig::default() };
    let out = simulate(&mut plant, &mut c, &Reference::uniform(7, 0.8, 5.0, 1), &cfg).unwrap();
    assert!(out.metrics.saturated_frac > 0.1, "{}", out.metrics.saturated_frac);
    let rec = out.record.unwrap();
    assert!(rec.torque.iter().all(|t| t.abs() <= 20.0));
    assert!(out.metrics.max_torque > 20.0, "max_torque is the commanded torque");
}

/// The closed loop by hand, with the delay and sensing done here, to check
/// `simulate`'s bookkeeping.
fn manual_run(delay: usize, sensing: Option<&Sensing>, rounds: usize) -> f64 {
    let truth = wam();
    let est = noisy(&truth, 0.2, 9);
    let a =
        Adaptation::new(AdaptationLaw::Natural(NaturalStep::Euler), 1.0, &est, &(0..7).collect::<Vec<_>>()).unwrap();
    let mut c = AdaptiveController::new(ControlLaw::paper(), a, est, 1e-3).unwrap();
    let mut plant = Plant::new(truth, Integrator::SemiImplicitEuler);
    let reference = Reference::uniform(7, 0.8, 5.0, rounds);
    let mut d = Desired::zeros(7);
    reference.eval(0.0, &mut d);
    plant.reset(&d.q, &d.qd).unwrap();
    let mut sensor = sensing.map(|s| Sensor::new(7, s, 1e-3).unwrap());
    let mut history: Vec<Vec<f64>> = Vec::new();
    let mut sum = 0.0;
    let ticks = 5000 * rounds;
    for k in 0..ticks {
        reference.eval(k as f64 / 1000.0, &mut d);
        for i in 0..7 {
            sum += (plant.q()[i] - d.q[i]).to_degrees().powi(2);
        }
        let (q, qd) = match sensor.as_mut() {
            Some(s) => {
                let (a, b) = s.measure(plant.q(), plant.qd());
                (a.to_vec(), b.to_vec())
            }
            None => (plant.q().to_vec(), plant.qd().to_vec()),
        };
        let u = c.tick(&q, &qd, &[0.0; 7], &d).unwrap().to_vec();
        history.push(u);
        let applied = history[k.saturating_sub(delay)].clone();
        for _ in 0..10 {
            plant.step(&applied, 1e-4).unwrap();
        }
    }
    (sum / (7 * ticks) as f64).sqrt()
}

#[test]
fn delay_and_sensing_in_simulate_match_a_hand_written_loop() {
    let sensing = Sensing { resolution: 1e-4, noise_std: 2e-4, velocity_cutoff_hz: 80.0, seed: 42 };
    for (delay, s) in [(0, None), (3, None), (2, Some(&sensing))] {
        let truth = wam();
        let est = noisy(&truth, 0.2, 9);
        let a = Adaptation::new(AdaptationLaw::Natural(NaturalStep::Euler), 1.0, &est, &(0..7).collect::<Vec<_>>())
            .unwrap();
        let mut c = AdaptiveController::new(ControlLaw::paper(), a, est, 1e-3).unwrap();
        let mut plant = Plant::new(truth, Integrator::SemiImplicitEuler);
        let cfg = SimConfig { delay_ticks: delay, sensing: s.cloned(), ..SimConfig::default() };
        let out = simulate(&mut plant, &mut c, &Reference::uniform(7, 0.8, 5.0, 1), &cfg).unwrap();
        let want = manual_run(delay, s, 1);
        assert!((out.metrics.rms_deg - want).abs() <= 1e-12 * want, "delay {delay}: {} vs {want}", out.metrics.rms_deg);
    }
    // A longer delay hurts: 5 ticks track worse than none.
    assert!(manual_run(5, None, 1) > manual_run(0, None, 1));
}

#[test]
fn natural_and_pullback_laws_refuse_non_positive_joint_guesses() {
    let est = wam(); // no armature, no friction
    for law in [AdaptationLaw::Natural(NaturalStep::Euler), AdaptationLaw::ConstPullback] {
        let a = Adaptation::new(law, 1.0, &est, &[0]).unwrap();
        let e = a.with_joints(&[2], JointParamSelection::ALL, &est, None).unwrap_err();
        assert!(matches!(e, ControlError::NonPositiveJointEstimate { .. }), "{e:?}");
        let msg = e.to_string();
        assert!(msg.contains(&est.joint(2).name) && msg.contains("armature"), "{msg}");
    }
    // The Euclidean law starts anywhere.
    let a = Adaptation::new(AdaptationLaw::Euclidean, 1.0, &est, &[0]).unwrap();
    assert!(a.with_joints(&[2], JointParamSelection::ALL, &est, None).is_ok());
    let a = Adaptation::new(AdaptationLaw::Euclidean, 1.0, &est, &[0]).unwrap();
    assert!(a.with_joints(&[9], JointParamSelection::ALL, &est, None).is_err());
    let a = Adaptation::new(AdaptationLaw::Euclidean, 1.0, &est, &[0]).unwrap();
    assert!(a.with_joints(&[1], JointParamSelection::ALL, &est, Some(-1.0)).is_err());
}

#[test]
fn joint_part_of_b_is_the_joint_regressor_transpose_times_r() {
    let truth = with_joints(wam(), &ARMATURE, &VISCOUS, &COULOMB);
    let est = with_joints(noisy(&truth, 0.2, 4), &[0.1; 7], &[0.1; 7], &[0.1; 7]);
    let mut c = controller(AdaptationLaw::Euclidean, 5e-5, est.clone(), JointParamSelection::ALL, None);
    let reference = Reference::uniform(7, 0.8, 5.0, 1);
    let mut d = Desired::zeros(7);
    reference.eval(1.3, &mut d);
    let q: Vec<f64> = d.q.iter().map(|x| x + 0.02).collect();
    let qd: Vec<f64> = d.qd.iter().map(|x| x - 0.03).collect();
    c.compute(&q, &qd, &[0.0; 7], &d).unwrap();
    let r = c.r().to_vec();
    let lambda = 10.0;
    let a: Vec<f64> = (0..7).map(|i| d.qdd[i] - lambda * (qd[i] - d.qd[i]) - lambda * r[i]).collect();
    let mut data = Data::new(&est);
    let sign = AdaptiveController::DEFAULT_FRICTION_SIGN;
    let yj = nac_multibody::joint_regressor(&est, &mut data, &qd, &a, sign).unwrap().clone();
    let bj = yj.transpose() * nalgebra::DVector::from_vec(r);
    let ours = &c.b()[70..];
    for k in 0..21 {
        assert!((bj[k] - ours[k]).abs() < 1e-12 * (1.0 + bj[k].abs()), "entry {k}: {} vs {}", bj[k], ours[k]);
    }
    // The torque includes friction compensation on the measured velocity.
    let mut bare = c.estimate().clone();
    for j in 0..7 {
        bare.set_joint_params_unchecked(j, JointParams { viscous: 0.0, coulomb: 0.0, ..*c.estimate().joint_params(j) });
    }
    let adapt = Adaptation::new(AdaptationLaw::NoAdaptation, 0.0, &bare, &[]).unwrap();
    let mut plain = AdaptiveController::new(ControlLaw::paper(), adapt, bare, 1e-3).unwrap();
    plain.compute(&q, &qd, &[0.0; 7], &d).unwrap();
    for j in 0..7 {
        let f = 0.1 * qd[j] + 0.1 * SignFunction::Tanh { velocity_scale: 0.05 }.eval(qd[j]);
        assert!((c.torque()[j] - plain.torque()[j] - f).abs() < 1e-12, "joint {j}");
    }
}

#[test]
fn joint_parameters_alone_can_be_adapted_with_the_links_known() {
    // No link adapted (an empty link list), every joint parameter adapted
    // from a small guess: with the links' true inertias the natural law
    // learns the friction and armature alone, and leaves the links as given.
    let truth = with_joints(wam(), &ARMATURE, &VISCOUS, &COULOMB);
    let guessed = with_joints(wam(), &[0.01; 7], &[0.01; 7], &[0.01; 7]);
    let law = AdaptationLaw::Natural(NaturalStep::Euler);
    let fixed = Adaptation::new(AdaptationLaw::NoAdaptation, 0.0, &guessed, &[]).unwrap();
    let adapted = Adaptation::new(law, 1.0, &guessed, &[])
        .unwrap()
        .with_joints(&(0..7).collect::<Vec<_>>(), JointParamSelection::ALL, &guessed, None)
        .unwrap();
    assert!(adapted.adapts_joints() && adapted.adapts_friction());
    let reference = Reference::uniform(7, 0.8, 5.0, 3);
    let mut outcomes = Vec::new();
    for a in [fixed, adapted] {
        let mut c = AdaptiveController::new(ControlLaw::paper(), a, guessed.clone(), 1e-3).unwrap();
        let mut plant = Plant::new(truth.clone(), Integrator::SemiImplicitEuler);
        let out = simulate(&mut plant, &mut c, &reference, &SimConfig::default()).unwrap();
        for i in 0..7 {
            assert_eq!(c.estimate().link_params(i), truth.link_params(i), "link {i} changed");
        }
        outcomes.push((out.metrics.rms_last_round_deg, c.estimate().clone()));
    }
    let ((held, _), (learnt, est)) = (&outcomes[0], &outcomes[1]);
    assert!(learnt < &(0.5 * held), "joints adapted: {learnt} deg in the last round, guess held: {held}");
    // Every viscous and Coulomb estimate, and the armature of joints 0-3,
    // moved up from the 0.01 guess towards its larger true value (slowly:
    // dtheta/dt scales with theta^2 near a small guess). The wrist's true
    // armatures are below the guess; theirs are only required positive.
    for j in 0..7 {
        let p = est.joint_params(j);
        assert!(p.viscous > 0.01 && p.coulomb > 0.01, "joint {j}: {p:?} did not grow from the guess");
        assert!(p.armature > if j < 4 { 0.01 } else { 0.0 }, "joint {j}: {p:?}");
    }
}

#[test]
fn an_exact_step_past_the_half_line_is_a_typed_error_naming_the_joint() {
    // The exact step in 1/theta: 1/theta+ = 1/theta + h b. With theta = 0.01
    // (1/theta = 100) and h = 1e-3, any b < -1e5 has no positive solution:
    // the continuous law escapes to infinity within the period.
    let est = with_joints(wam(), &[0.01; 7], &[0.01; 7], &[0.01; 7]);
    let law = AdaptationLaw::Natural(NaturalStep::ExactInverse);
    let mut a =
        Adaptation::new(law, 1.0, &est, &[]).unwrap().with_joints(&[2], JointParamSelection::ALL, &est, None).unwrap();
    let mut b = vec![0.0; 10 * 7 + 3 * 7];
    let viscous_of_joint_2 = 10 * 7 + 3 * 2 + 1;
    let mut model = est.clone();
    b[viscous_of_joint_2] = -0.99e5;
    a.update(&b, 1e-3, &mut model).unwrap();
    let grown = model.joint_params(2).viscous;
    assert!((grown - 1.0).abs() < 1e-9, "a step just inside: 1/theta = 100 - 99, got theta = {grown}");
    b[viscous_of_joint_2] = -1.01e5;
    let mut model = est.clone();
    match a.update(&b, 1e-3, &mut model) {
        Err(ControlError::LeftHalfLine { joint, parameter, .. }) => {
            assert_eq!(joint, est.joint(2).name);
            assert_eq!(parameter, "viscous");
        }
        other => panic!("expected LeftHalfLine, got {other:?}"),
    }
    // The retraction takes the same step without leaving the half-line.
    let law = AdaptationLaw::Natural(NaturalStep::Retraction);
    let mut r =
        Adaptation::new(law, 1.0, &est, &[]).unwrap().with_joints(&[2], JointParamSelection::ALL, &est, None).unwrap();
    let mut model = est.clone();
    r.update(&b, 1e-3, &mut model).unwrap();
    assert!(model.joint_params(2).viscous > 0.01);
}
