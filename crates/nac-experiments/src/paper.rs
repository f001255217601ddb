//! The paper's experiments (sec. V, Figures 1-3) and our gain study, as
//! values of [`Experiment`].

use crate::ExperimentError;
use crate::realism::{JointAdaptationSpec, JointValues, PerJoint, PlantSpec, SensingSpec, TorqueLimits};
use crate::spec::{
    Adapted, Cases, ControllerSpec, Experiment, GainSpec, PayloadSpec, ShapeSpec, SimSpec, TrajectorySpec,
};

/// The bundled WAM, relative to the workspace root.
pub const WAM_URDF: &str = "assets/robots/wam7.urdf";

/// Names of the built-in experiments, in the order `all` runs them.
pub const BUILT_IN: [&str; 8] =
    ["fig1", "fig2", "fig3", "gains", "friction", "friction-noise", "friction-delay", "friction-gains"];

/// The WAM's rotor inertias reflected to the joints (kg m^2): OpenRAVE
/// `src/robots/wam7.kinbody.xml`, `rotorinertia` (identical to btclient's
/// `rotorI`); see docs/wam7.md.
pub const WAM_ARMATURE: [f64; 7] = [0.201, 0.182, 0.067, 0.034, 0.0033224, 0.0033224, 0.000466939];

/// Viscous friction of the WAM's joints (N m s/rad): the joint damping of
/// the jhu-lcsr `barrett_model` URDF (its `b = 0.5` times 1.8, 0.5, 1.5,
/// 0.8, 0.5, 0.1, 0.1), a simulation model's values, not an identification.
pub const WAM_VISCOUS: [f64; 7] = [0.9, 0.25, 0.75, 0.4, 0.25, 0.05, 0.05];

/// Coulomb friction of the WAM's joints (N m): no published identification
/// was found, so 1 % of each joint's peak torque (OpenRAVE `maxtorque`,
/// the URDF effort limits), a stated assumption (docs/wam7.md).
pub const WAM_COULOMB: [f64; 7] = [0.773, 1.606, 0.956, 0.294, 0.116, 0.116, 0.027];

/// The coarsest joint-side encoder resolution of the WAM (deg per count):
/// the wrist's 4096-count motor encoders through the 9.7:1 transmission
/// (docs/wam7.md), applied to every joint.
pub const WAM_ENCODER_RESOLUTION_DEG: f64 = 360.0 / (4096.0 * 9.7);

const PAPER_LAWS: [&str; 4] = ["no-adaptation", "euclidean", "const-pullback", "natural"];

fn laws() -> Vec<String> {
    PAPER_LAWS.iter().map(|s| s.to_string()).collect()
}

fn base(name: &str, description: &str) -> Experiment {
    Experiment {
        name: name.to_string(),
        description: description.to_string(),
        seed: 2018,
        robot: WAM_URDF.to_string(),
        laws: laws(),
        draws: 100,
        adapted: Adapted::All,
        controller: ControllerSpec::SlotineLi { lambda: 10.0 },
        trajectory: TrajectorySpec { period: 5.0, amplitudes: vec![0.8; 4], joints: None },
        cases: Cases::Noise { sigmas: vec![0.4] },
        gains: GainSpec::default(),
        sim: SimSpec::default(),
        timeseries_every: None,
        plant: Default::default(),
        joint_adaptation: None,
    }
}

/// Figure 1: RMS error versus the noise of the initial estimate,
/// `sigma = 0.05, 0.10, ..., 0.40`, 100 draws each, all links adapted,
/// `A = 0.8 rad`, `T = 5 s`. The paper does not give the run length; we run
/// 4 rounds (20 s), long enough for the adaptive laws to settle.
pub fn fig1() -> Experiment {
    Experiment {
        cases: Cases::Noise { sigmas: (1..=8).map(|k| k as f64 * 0.05).map(|s| (s * 100.0).round() / 100.0).collect() },
        ..base("fig1", "RMS tracking error versus noise on the initial estimate (paper Fig. 1)")
    }
}

/// Figure 2: `sigma = 0.4`, rounds of amplitude 0.4, 0.6, 0.8, 1.0, 1.2 rad
/// in sequence, repeated 3 times, adaptation carried across rounds.
pub fn fig2() -> Experiment {
    let seq = [0.4, 0.6, 0.8, 1.0, 1.2];
    Experiment {
        trajectory: TrajectorySpec {
            period: 5.0,
            amplitudes: seq.iter().cycle().take(15).copied().collect(),
            joints: None,
        },
        ..base(
            "fig2",
            "Per-round RMS error over a varied sequence of trajectory amplitudes at sigma = 0.4 (paper Fig. 2)",
        )
    }
}

/// The payloads of Figure 3 and the initial guess, centred 0.1 m beyond the
/// tool plate along its z axis (the paper does not say where the load sits;
/// see docs/results.md). `Ellipsoid2` is offset by (0.05, 0.04, -0.07) m from
/// the guess, as in the paper.
pub fn fig3_payloads() -> (PayloadSpec, Vec<PayloadSpec>) {
    let at = [0.0, 0.0, 0.1];
    let guess = PayloadSpec {
        name: "guess".into(),
        mass: 1.0,
        shape: ShapeSpec::Sphere { radius: 0.1 },
        center: at,
        rpy: [0.0; 3],
    };
    let payloads = vec![
        PayloadSpec {
            name: "Sphere".into(),
            mass: 3.0,
            shape: ShapeSpec::Sphere { radius: 0.05 },
            center: at,
            rpy: [0.0; 3],
        },
        PayloadSpec {
            name: "Ellipsoid1".into(),
            mass: 3.0,
            shape: ShapeSpec::Ellipsoid { semi_axes: [0.0323, 0.3227, 0.0323] },
            center: at,
            rpy: [0.0; 3],
        },
        PayloadSpec {
            name: "Ellipsoid2".into(),
            mass: 3.0,
            shape: ShapeSpec::Ellipsoid { semi_axes: [0.1375, 0.2165, 0.1082] },
            center: [0.05, 0.04, 0.1 - 0.07],
            rpy: [0.0; 3],
        },
    ];
    (guess, payloads)
}

/// Figure 3: only the last link adapted, 3 kg payloads against a 1 kg sphere
/// guess, 20 rounds of amplitude 0.8 rad; per-round RMS and the
/// instantaneous RMS time series (every 10 ms).
pub fn fig3() -> Experiment {
    let (guess, payloads) = fig3_payloads();
    Experiment {
        draws: 1,
        adapted: Adapted::Last,
        trajectory: TrajectorySpec { period: 5.0, amplitudes: vec![0.8; 20], joints: None },
        cases: Cases::Payload { frame: "tool_plate_link".into(), guess, payloads },
        timeseries_every: Some(10),
        ..base("fig3", "Adaptation of the last link to unknown 3 kg payloads from a 1 kg sphere guess (paper Fig. 3)")
    }
}

/// Our gain study (not the paper's): RMS error versus `1/gamma` over a log
/// grid from 1/100 to 100 times each law's paper value, at `sigma = 0.2` and
/// `0.4`, 10 draws per point, 4 rounds; with the natural law also stepped
/// exactly in `P^-1` and by the exponential retraction, to see whether the
/// discrete step matters at high gains.
pub fn gains() -> Experiment {
    let mut laws = laws();
    laws.extend(["natural-exact-inverse".to_string(), "natural-retraction".to_string()]);
    Experiment {
        laws,
        draws: 10,
        cases: Cases::Noise { sigmas: vec![0.2, 0.4] },
        gains: GainSpec {
            inv_gamma: Default::default(),
            grid: Some((-4..=4).map(|k| 10f64.powf(k as f64 / 2.0)).collect()),
        },
        ..base("gains", "Sensitivity of each law to its single gain 1/gamma (ours, not in the paper)")
    }
}

fn wam_joints() -> JointValues {
    JointValues {
        armature: PerJoint::Each(WAM_ARMATURE.to_vec()),
        viscous: PerJoint::Each(WAM_VISCOUS.to_vec()),
        coulomb: PerJoint::Each(WAM_COULOMB.to_vec()),
    }
}

/// The joint-parameter guess of the friction experiments: 0.01 for every
/// armature (kg m^2), viscous (N m s/rad) and Coulomb (N m) coefficient.
fn joint_guess() -> JointValues {
    JointValues { armature: PerJoint::All(0.01), viscous: PerJoint::All(0.01), coulomb: PerJoint::All(0.01) }
}

/// The laws of the friction experiments: the paper's four and the natural
/// law's retraction step, which keeps joint parameters positive at any gain.
fn friction_laws() -> Vec<String> {
    let mut l = laws();
    l.push("natural-retraction".into());
    l
}

fn joint_adaptation(modes: &[&str]) -> JointAdaptationSpec {
    JointAdaptationSpec {
        modes: modes.iter().map(|s| s.to_string()).collect(),
        guess: joint_guess(),
        adapt: ["armature", "viscous", "coulomb"].iter().map(|s| s.to_string()).collect(),
        inv_gamma: Default::default(),
        sign_velocity: 0.05,
    }
}

/// The WAM with its armature and friction (Coulomb-Stribeck law with the
/// default smooth sign), ideal sensing.
fn friction_plant() -> PlantSpec {
    PlantSpec { joints: Some(wam_joints()), ..PlantSpec::default() }
}

/// The friction plant with the WAM's torque limits and encoders (noise
/// `noise_deg`, velocity filtered at 50 Hz).
fn realistic_plant(noise_deg: f64) -> PlantSpec {
    PlantSpec {
        torque_limits: TorqueLimits::Named("urdf".into()),
        sensing: Some(SensingSpec { resolution_deg: WAM_ENCODER_RESOLUTION_DEG, noise_deg, velocity_cutoff_hz: 50.0 }),
        ..friction_plant()
    }
}

/// Joint friction and rotor inertia (issue 8): the WAM with its armature and
/// friction in the plant, initial estimates as in Fig. 1 at `sigma = 0.1`
/// and `0.4`; every law once adapting the links only (friction and armature
/// uncompensated, `none`) and once also adapting every joint's three
/// parameters from a small guess (`adapted`; no-adaptation then holds the
/// guess, `fixed`). One gain per law, the paper's.
pub fn friction() -> Experiment {
    Experiment {
        draws: 10,
        laws: friction_laws(),
        cases: Cases::Noise { sigmas: vec![0.1, 0.4] },
        plant: friction_plant(),
        joint_adaptation: Some(joint_adaptation(&["none", "adapted"])),
        ..base("friction", "Links only vs links and joint parameters on the WAM with armature and friction (ours)")
    }
}

/// Robustness to measurement noise (issue 8): the friction plant with the
/// WAM's torque limits and encoders, encoder noise from none to 0.1 deg,
/// links and joint parameters adapted, `sigma = 0.1`.
pub fn friction_noise() -> Experiment {
    Experiment {
        draws: 6,
        laws: friction_laws(),
        cases: Cases::Sensing { sigma: 0.1, noise_deg: vec![0.0, 0.005, 0.02, 0.05, 0.1] },
        plant: realistic_plant(0.0),
        joint_adaptation: Some(joint_adaptation(&["adapted"])),
        ..base("friction-noise", "RMS error versus encoder noise on the realistic WAM plant (ours)")
    }
}

/// Robustness to control delay (issue 8): the realistic plant with encoder
/// noise 0.005 deg, delays of 0 to 8 control ticks, links and joint
/// parameters adapted, `sigma = 0.1`.
pub fn friction_delay() -> Experiment {
    Experiment {
        draws: 6,
        laws: friction_laws(),
        cases: Cases::Delay { sigma: 0.1, ticks: vec![0, 1, 2, 4, 8] },
        plant: realistic_plant(0.005),
        joint_adaptation: Some(joint_adaptation(&["adapted"])),
        ..base("friction-delay", "RMS error versus control delay on the realistic WAM plant (ours)")
    }
}

/// One gain for links and joints, or two (issue 8): the friction plant,
/// `sigma = 0.1`, the joint parameters' gain swept from 1/100 to 10^4 times
/// each law's own (1: the single gain).
pub fn friction_gains() -> Experiment {
    Experiment {
        draws: 4,
        laws: ["euclidean", "const-pullback", "natural", "natural-retraction"].iter().map(|s| s.to_string()).collect(),
        cases: Cases::JointGain { sigma: 0.1, multipliers: (-2..=4).map(|k| 10f64.powi(k)).collect() },
        plant: friction_plant(),
        joint_adaptation: Some(joint_adaptation(&["adapted"])),
        ..base("friction-gains", "RMS error versus the joint parameters' gain, as a multiple of the links' (ours)")
    }
}

/// A built-in experiment by name.
///
/// # Errors
/// [`ExperimentError::UnknownExperiment`] listing the known names.
pub fn built_in(name: &str) -> Result<Experiment, ExperimentError> {
    match name {
        "fig1" => Ok(fig1()),
        "fig2" => Ok(fig2()),
        "fig3" => Ok(fig3()),
        "gains" => Ok(gains()),
        "friction" => Ok(friction()),
        "friction-noise" => Ok(friction_noise()),
        "friction-delay" => Ok(friction_delay()),
        "friction-gains" => Ok(friction_gains()),
        _ => Err(ExperimentError::UnknownExperiment { name: name.to_string(), known: BUILT_IN.join(", ") }),
    }
}

/// The `bad-prior` experiment (issue 9): the setting of Fig. 3 with its
/// three payloads as truths and four guesses, from the paper's 1 kg sphere
/// to ones that miss the load's mass almost entirely or misplace it; the
/// direct and composite natural laws, the direct and composite Euclidean
/// laws, and the indirect scheme with the initial guess and with the
/// current estimate as prior; 10 rounds of the paper's trajectory.
pub fn bad_prior() -> crate::BadPriorExperiment {
    let (paper_guess, payloads) = fig3_payloads();
    let sphere = |name: &str, mass: f64, radius: f64, center: [f64; 3]| PayloadSpec {
        name: name.into(),
        mass,
        shape: ShapeSpec::Sphere { radius },
        center,
        rpy: [0.0; 3],
    };
    let guesses = vec![
        PayloadSpec { name: "paper".into(), ..paper_guess },
        sphere("light", 0.3, 0.05, [0.0, 0.0, 0.1]),
        sphere("tiny", 0.05, 0.02, [0.0, 0.0, 0.1]),
        sphere("misplaced", 0.3, 0.05, [0.15, -0.15, -0.05]),
    ];
    crate::BadPriorExperiment {
        name: "bad-prior".into(),
        description:
            "Fig. 3 payloads from wrong guesses of increasing distance: direct, composite and indirect schemes (ours)"
                .into(),
        robot: WAM_URDF.into(),
        frame: "tool_plate_link".into(),
        laws: [
            "natural",
            "composite-natural",
            "euclidean",
            "composite-euclidean",
            "indirect-initial",
            "indirect-current",
        ]
        .map(String::from)
        .to_vec(),
        rounds: 10,
        period: 5.0,
        amplitude: 0.8,
        controller: ControllerSpec::SlotineLi { lambda: 10.0 },
        composite: crate::bad_prior::CompositeSpec { kappa: 1.0, bandwidth: 20.0 },
        indirect: Default::default(),
        sim: SimSpec::default(),
        payloads,
        guesses,
    }
}

/// The reduced `bad-prior` for `--quick`: the first guess (the paper's) and
/// the last one listed (`misplaced` in the bundled file), 3 rounds.
pub fn quick_bad_prior(mut e: crate::BadPriorExperiment) -> crate::BadPriorExperiment {
    e.rounds = e.rounds.min(3);
    if e.guesses.len() > 2 {
        let last = e.guesses.len() - 1;
        e.guesses = vec![e.guesses[0].clone(), e.guesses[last].clone()];
    }
    e
}

/// A reduced version for a quick look (about a minute for all four on two
/// cores): few draws, fewer rounds, a coarser gain grid. Same seeds, so its
/// trials are a subset-like sample of the full study, not the same numbers.
pub fn quick(mut e: Experiment) -> Experiment {
    e.draws = e.draws.min(if e.gains.grid.is_some() { 2 } else { 3 });
    if e.trajectory.amplitudes.len() > 15 {
        e.trajectory.amplitudes.truncate(4);
    }
    if let Some(grid) = &mut e.gains.grid {
        *grid = grid.iter().copied().step_by(2).collect();
    }
    e
}
