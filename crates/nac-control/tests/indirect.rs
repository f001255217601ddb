//! The indirect scheme in closed loop on the WAM, in the setting of the
//! paper's Fig. 3 (only the last link identified, a 3 kg payload): a true
//! prior stays at the truth, a wrong guess converges toward the truth's
//! identifiable part, every estimate is physically consistent, and bad
//! settings are refused naming the value.

use nac_control::*;
use nac_multibody::Model;
use nac_spatial::{Se3, Vec3};
use nac_spd::{Shape, Vec10};

fn wam() -> Model {
    Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/wam7.urdf")).unwrap()
}

fn with_payload(shape: Shape, mass: f64, center: [f64; 3]) -> Model {
    let mut m = wam();
    let p = Payload {
        name: "load".into(),
        shape,
        mass,
        pose: Se3::from_xyz_rpy(Vec3::from(center), Vec3::zeros()),
        frame: "tool_plate_link".into(),
    };
    p.attach_to(&mut m).unwrap();
    m
}

/// The paper's pipe-shaped load, 'Ellipsoid1'.
fn ellipsoid1() -> Model {
    with_payload(Shape::Ellipsoid { semi_axes: [0.0323, 0.3227, 0.0323] }, 3.0, [0.0, 0.0, 0.1])
}

/// The paper's blind guess: a 1 kg sphere of radius 0.1 m.
fn guess() -> Model {
    with_payload(Shape::Sphere { radius: 0.1 }, 1.0, [0.0, 0.0, 0.1])
}

fn indirect(estimate: Model, settings: IndirectSettings) -> Result<AdaptiveController, ControlError> {
    let a = Adaptation::new(AdaptationLaw::NoAdaptation, 0.0, &estimate, &[6])?;
    AdaptiveController::new(ControlLaw::paper(), a, estimate, 1e-3)?.with_indirect(settings)
}

/// Simulates `rounds` rounds of the paper's trajectory; returns the
/// per-round RMS (deg), checking consistency on every tick.
fn run(c: &mut AdaptiveController, truth: &Model, rounds: usize) -> Vec<f64> {
    let reference = Reference::uniform(7, 0.8, 5.0, rounds);
    let mut plant = Plant::new(truth.clone(), Integrator::SemiImplicitEuler);
    let cfg = SimConfig::default();
    let out = simulate(&mut plant, c, &reference, &cfg).unwrap();
    assert_eq!(out.termination, Termination::Completed);
    assert_eq!(out.metrics.frac_inconsistent, 0.0, "an estimate became inconsistent");
    out.rounds.iter().map(|r| r.rms_deg).collect()
}

/// `(x - x_true)^T S_AA (x - x_true) / S_w`: the mean squared torque the
/// estimate mispredicts on the window (the identifiable part of its error).
fn window_error(c: &AdaptiveController, x: &Vec10, truth: &Vec10) -> f64 {
    let s = c.indirect().unwrap().statistics();
    let d: Vec<f64> = (x - truth).iter().copied().collect();
    let p = s.cols();
    let mut e = 0.0;
    for i in 0..p {
        for j in 0..p {
            e += d[i] * s.aa()[j * p + i] * d[j];
        }
    }
    e / s.weight()
}

#[test]
fn a_true_prior_stays_at_the_truth() {
    let truth = ellipsoid1();
    let mut c = indirect(truth.clone(), IndirectSettings::default()).unwrap();
    let rms = run(&mut c, &truth, 2);
    let (phi, phi0) = (c.estimate().link_params(6), truth.link_params(6));
    let rel = (phi - phi0).norm() / phi0.norm();
    // Only the O(h^2) filter residual and the plant's discretisation perturb it.
    assert!(rel < 1e-3, "relative distance from the truth {rel:e}: {phi:?}");
    assert!(c.indirect().unwrap().solves() >= 49);
    assert_eq!(c.indirect().unwrap().failures(), 0);
    assert!(rms.iter().all(|&r| r < 0.05), "{rms:?}");
}

#[test]
fn a_wrong_guess_converges_toward_the_identifiable_part_of_the_truth() {
    let truth = ellipsoid1();
    let start = *guess().link_params(6);
    let phi_true = *truth.link_params(6);
    let settings = IndirectSettings { gamma: 1e-7, ..IndirectSettings::default() };
    let mut c = indirect(guess(), settings).unwrap();
    let rms = run(&mut c, &truth, 4);
    let x = *c.estimate().link_params(6);
    let before = window_error(&c, &start, &phi_true);
    let after = window_error(&c, &x, &phi_true);
    assert!(after < 1e-3 * before, "window error {after:e} from {before:e}");
    // The mass, the first moment of a gravity-loaded link, is identified.
    assert!((x[0] - phi_true[0]).abs() < 0.05 * phi_true[0], "mass {} vs {}", x[0], phi_true[0]);
    // Tracking improves as the estimate does.
    assert!(rms[3] < 0.5 * rms[0], "{rms:?}");
    assert!(nac_spd::consistency(&x).relative() > 0.0);
}

#[test]
fn the_current_estimate_as_prior_also_converges_and_stays_consistent() {
    let truth = ellipsoid1();
    let settings = IndirectSettings { prior: IndirectPrior::Current, ..IndirectSettings::default() };
    let mut c = indirect(guess(), settings).unwrap();
    let rms = run(&mut c, &truth, 3);
    let x = *c.estimate().link_params(6);
    assert!((x[0] - truth.link_params(6)[0]).abs() < 0.05 * 3.0, "mass {}", x[0]);
    assert!(rms[2] < 0.5 * rms[0], "{rms:?}");
}

#[test]
fn bad_settings_are_refused_naming_the_value() {
    let check = |s: IndirectSettings, want: &str| {
        let e = indirect(guess(), s).unwrap_err().to_string();
        assert!(e.contains(want), "{e} should mention {want}");
    };
    let d = IndirectSettings::default();
    check(IndirectSettings { window: -1.0, ..d }, "-1");
    check(IndirectSettings { update_period: 0.0, ..d }, "update period");
    check(IndirectSettings { update_period: 0.0015, ..d }, "0.0015");
    check(IndirectSettings { gamma: f64::NAN, ..d }, "gamma");
    check(IndirectSettings { max_iterations: 0, ..d }, "iterations");
    check(IndirectSettings { bandwidth: -3.0, ..d }, "-3");
    // Not together with a composite law; not without adapted links.
    let a = Adaptation::new(AdaptationLaw::Natural(NaturalStep::Euler), 1.0, &guess(), &[6]).unwrap();
    let c = AdaptiveController::new(ControlLaw::paper(), a, guess(), 1e-3).unwrap().with_composite(1.0, 20.0).unwrap();
    assert!(c.with_indirect(d).unwrap_err().to_string().contains("composite"));
    let a = Adaptation::new(AdaptationLaw::NoAdaptation, 0.0, &guess(), &[]).unwrap();
    let c = AdaptiveController::new(ControlLaw::paper(), a, guess(), 1e-3).unwrap();
    assert!(c.with_indirect(d).unwrap_err().to_string().contains("adapted links"));
    // An inconsistent initial estimate cannot be the prior.
    let mut bad = guess();
    let mut phi = *bad.link_params(6);
    phi[4] = -1.0;
    bad.set_link_params(6, &phi);
    assert!(matches!(indirect(bad, d), Err(ControlError::InconsistentInitialEstimate { .. })));
}
