//! Trials: the enumeration of an experiment into independent runs, their
//! seeds, and running one.

use crate::ExperimentError;
use crate::realism::JointMode;
use crate::spec::{Cases, Experiment};
use nac_control::{
    Adaptation, AdaptationLaw, AdaptiveController, Plant, Reference, SimOutcome, perturbed_estimate, simulate,
};
use nac_multibody::{JointParams, Model, SignFunction};
use rand::SeedableRng;

/// One run: a case (noise level or payload), a law with its gain, a draw.
#[derive(Clone, Debug, PartialEq)]
pub struct Trial {
    /// Position in the experiment's enumeration (the trial's identity).
    pub index: usize,
    /// Index of the case in the experiment's case list.
    pub case_index: usize,
    /// Case label: empty for noise sweeps, the payload name otherwise.
    pub case: String,
    /// Noise level of the initial estimate (0 for payload cases).
    pub sigma: f64,
    /// The law.
    pub law: AdaptationLaw,
    /// Its `1/gamma`.
    pub inv_gamma: f64,
    /// The draw, from 0.
    pub draw: usize,
    /// The seed of this draw's noise: a function of the experiment seed, the
    /// case and the draw only, so every law (and gain) of a draw starts from
    /// the same estimate (for the robustness cases, of the draw only, so
    /// every noise level and delay starts from the same estimates too).
    pub seed: u64,
    /// How the controller treats the joint parameters (`None` in the
    /// paper's experiments).
    pub joint_mode: JointMode,
    /// Standard deviation of the encoder noise (deg; 0 with ideal sensing).
    pub noise_deg: f64,
    /// Control delay (ticks).
    pub delay_ticks: usize,
    /// The gain `1/gamma_J` of the joint parameters, when they are adapted
    /// (0 otherwise).
    pub joint_inv_gamma: f64,
}

/// SplitMix64 (Steele, Lea and Flood 2014): a fixed, well-mixed hash of the
/// seed and the trial coordinates.
fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of draw `draw` of case `case` in an experiment seeded `seed`.
pub fn draw_seed(seed: u64, case: usize, draw: usize) -> u64 {
    splitmix(splitmix(splitmix(seed) ^ case as u64) ^ draw as u64)
}

/// One case of an experiment: its label, the noise of the initial estimate,
/// the encoder noise and delay, and the case index its draws are seeded by.
struct CaseInfo {
    label: String,
    sigma: f64,
    noise_deg: f64,
    delay_ticks: usize,
    /// The joint gain as a multiple of the law's gain, if the case sets it.
    joint_gain: Option<f64>,
    seed_case: usize,
}

fn cases(exp: &Experiment) -> Vec<CaseInfo> {
    let base_noise = exp.plant.sensing.as_ref().map_or(0.0, |s| s.noise_deg);
    let base_delay = exp.plant.delay_ticks.max(0) as usize;
    let plain = |label: String, sigma: f64, seed_case: usize| CaseInfo {
        label,
        sigma,
        noise_deg: base_noise,
        delay_ticks: base_delay,
        joint_gain: None,
        seed_case,
    };
    match &exp.cases {
        Cases::Noise { sigmas } => sigmas.iter().enumerate().map(|(k, &s)| plain(String::new(), s, k)).collect(),
        Cases::Payload { payloads, .. } => {
            payloads.iter().enumerate().map(|(k, p)| plain(p.name.clone(), 0.0, k)).collect()
        }
        Cases::Sensing { sigma, noise_deg } => {
            noise_deg.iter().map(|&d| CaseInfo { noise_deg: d, ..plain(format!("noise {d} deg"), *sigma, 0) }).collect()
        }
        Cases::Delay { sigma, ticks } => ticks
            .iter()
            .map(|&t| {
                let t = t.max(0) as usize;
                CaseInfo { delay_ticks: t, ..plain(format!("delay {t} ticks"), *sigma, 0) }
            })
            .collect(),
        Cases::JointGain { sigma, multipliers } => multipliers
            .iter()
            .map(|&m| CaseInfo { joint_gain: Some(m), ..plain(format!("joint gain x{m}"), *sigma, 0) })
            .collect(),
    }
}

/// The joint gain of a trial of `law` with link gain `inv_gamma` (grid
/// multiple `mult` of the law's base gain) in mode `mode`: the case's
/// multiple of the link gain, or the experiment's separate joint gain (times
/// the grid multiple), or the link gain; 0 unless the joints are adapted.
fn joint_gain(
    exp: &Experiment,
    case: &CaseInfo,
    law: AdaptationLaw,
    inv_gamma: f64,
    mult: f64,
    mode: JointMode,
) -> f64 {
    let Some(spec) = exp.joint_adaptation.as_ref().filter(|_| mode == JointMode::Adapted) else { return 0.0 };
    match (case.joint_gain, spec.inv_gamma.get(law.name())) {
        (Some(m), _) => inv_gamma * m,
        (None, Some(g)) => g * mult,
        (None, None) => inv_gamma,
    }
}

/// Every trial of `exp`, in a fixed order: case, then gain multiplier, then
/// draw, then joint mode (if the experiment compares several), then law.
///
/// # Errors
/// [`ExperimentError::Invalid`] for unknown law names or joint modes.
pub fn enumerate(exp: &Experiment) -> Result<Vec<Trial>, ExperimentError> {
    let laws = exp.adaptation_laws()?;
    let modes = match &exp.joint_adaptation {
        Some(j) => {
            j.parsed_modes().map_err(|message| ExperimentError::Invalid { experiment: exp.name.clone(), message })?
        }
        None => vec![JointMode::None],
    };
    let grid = exp.gains.grid.clone().unwrap_or_else(|| vec![1.0]);
    let mut out = Vec::new();
    for (case_index, case) in cases(exp).iter().enumerate() {
        for (g, mult) in grid.iter().enumerate() {
            for draw in 0..exp.draws {
                for &mode in &modes {
                    for &law in &laws {
                        let adaptive = law != AdaptationLaw::NoAdaptation;
                        if !adaptive && g > 0 {
                            continue; // no gain to vary
                        }
                        let inv_gamma = if adaptive { exp.inv_gamma(law) * mult } else { 0.0 };
                        // Without adaptation an "adapted" guess is only held.
                        let joint_mode = if mode == JointMode::Adapted && !adaptive { JointMode::Fixed } else { mode };
                        out.push(Trial {
                            index: out.len(),
                            case_index,
                            case: case.label.clone(),
                            sigma: case.sigma,
                            law,
                            inv_gamma,
                            draw,
                            seed: draw_seed(exp.seed, case.seed_case, draw),
                            joint_mode,
                            noise_deg: case.noise_deg,
                            delay_ticks: case.delay_ticks,
                            joint_inv_gamma: joint_gain(exp, case, law, inv_gamma, *mult, joint_mode),
                        });
                    }
                }
            }
        }
    }
    Ok(out)
}

/// What one trial produced.
#[derive(Clone, Debug)]
pub struct TrialOutput {
    /// The trial.
    pub trial: Trial,
    /// The simulation outcome.
    pub outcome: SimOutcome,
    /// How many link estimates were redrawn for consistency.
    pub redraws: usize,
}

/// The true model and the initial estimate of a trial.
///
/// # Errors
/// [`ExperimentError::Trial`] if a payload cannot be attached.
pub fn models(exp: &Experiment, robot: &Model, trial: &Trial) -> Result<(Model, Model, usize), ExperimentError> {
    let fail = |message: String| ExperimentError::Trial { experiment: exp.name.clone(), trial: trial.index, message };
    let links = exp.adapted_links(robot.nv())?;
    // The true joint parameters, from the experiment if it gives them.
    let mut robot = robot.clone();
    if let Some(j) = &exp.plant.joints {
        j.apply(&mut robot, "plant.joints").map_err(fail)?;
    }
    let (truth, mut estimate, redraws) = match &exp.cases {
        Cases::Noise { .. } | Cases::Sensing { .. } | Cases::Delay { .. } | Cases::JointGain { .. } => {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(trial.seed);
            let (estimate, redraws) = perturbed_estimate(&robot, &links, trial.sigma, &mut rng);
            (robot, estimate, redraws)
        }
        Cases::Payload { frame, guess, payloads } => {
            let spec = &payloads[trial.case_index];
            let mut truth = robot.clone();
            spec.to_payload(frame).attach_to(&mut truth).map_err(|e| fail(e.to_string()))?;
            // The estimate: the adapted links as known without the load, plus the guess.
            let mut estimate = robot.clone();
            guess.to_payload(frame).attach_to(&mut estimate).map_err(|e| fail(e.to_string()))?;
            (truth, estimate, 0)
        }
    };
    // The estimate's joint parameters: nothing known, or the guess.
    match (trial.joint_mode, &exp.joint_adaptation) {
        (JointMode::Fixed | JointMode::Adapted, Some(j)) => {
            j.guess.apply(&mut estimate, "joint_adaptation.guess").map_err(fail)?
        }
        _ if exp.joint_adaptation.is_some() || exp.plant.joints.is_some() => {
            for k in 0..estimate.nv() {
                estimate.set_joint_params(k, JointParams::ZERO).map_err(|e| fail(e.to_string()))?;
            }
        }
        _ => {}
    }
    Ok((truth, estimate, redraws))
}

/// A salt that separates the encoder-noise stream from the estimate's.
const SENSOR_SALT: u64 = 0x5345_4E53_4F52_2121;

/// Runs one trial to completion (or divergence).
///
/// # Errors
/// [`ExperimentError::Trial`] if the controller cannot be set up.
pub fn run_trial(exp: &Experiment, robot: &Model, trial: &Trial) -> Result<TrialOutput, ExperimentError> {
    let fail = |message: String| ExperimentError::Trial { experiment: exp.name.clone(), trial: trial.index, message };
    let (truth, estimate, redraws) = models(exp, robot, trial)?;
    let links = exp.adapted_links(robot.nv())?;
    let mut config = exp.sim_config()?;
    let mut adaptation =
        Adaptation::new(trial.law, trial.inv_gamma, &estimate, &links).map_err(|e| fail(e.to_string()))?;
    if let (JointMode::Adapted, Some(j)) = (trial.joint_mode, &exp.joint_adaptation) {
        adaptation = j.attach(adaptation, &estimate, trial.joint_inv_gamma).map_err(fail)?;
    }
    let law = exp.control_law(robot.nv());
    let mut controller = AdaptiveController::new(law, adaptation, estimate, 1.0 / config.control_rate)
        .map_err(|e| fail(e.to_string()))?;
    if let Some(j) = &exp.joint_adaptation {
        controller
            .set_friction_sign(SignFunction::Tanh { velocity_scale: j.sign_velocity })
            .map_err(|e| fail(e.to_string()))?;
    }
    if exp.plant.sensing.is_some() {
        let seed = splitmix(trial.seed ^ SENSOR_SALT);
        config.sensing = Some(exp.plant.sensing_at(trial.noise_deg, seed).map_err(fail)?);
    }
    config.delay_ticks = trial.delay_ticks;
    let limits = exp.plant.limits(robot).map_err(fail)?;
    let mut plant = Plant::new(truth, config.integrator);
    plant.set_friction(exp.plant.friction_law()).map_err(|e| fail(e.to_string()))?;
    plant.set_torque_limits(limits.as_deref()).map_err(|e| fail(e.to_string()))?;
    let reference = Reference::Rounds { period: exp.trajectory.period, amplitudes: exp.trajectory.amplitudes.clone() };
    let outcome = simulate(&mut plant, &mut controller, &reference, &config).map_err(|e| fail(e.to_string()))?;
    Ok(TrialOutput { trial: trial.clone(), outcome, redraws })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper;

    #[test]
    fn enumeration_sizes_and_pairing() {
        let t = enumerate(&paper::fig1()).unwrap();
        assert_eq!(t.len(), 8 * 100 * 4);
        assert!(t.iter().enumerate().all(|(i, x)| x.index == i));
        // The four laws of a draw share the seed; different draws do not.
        assert!(t[0..4].iter().all(|x| x.seed == t[0].seed));
        assert_ne!(t[0].seed, t[4].seed);
        let g = enumerate(&paper::gains()).unwrap();
        // 2 sigmas x (9 gains x 10 draws x 5 adaptive laws + 10 draws of no-adaptation)
        assert_eq!(g.len(), 2 * (9 * 10 * 5 + 10));
        let f3 = enumerate(&paper::fig3()).unwrap();
        assert_eq!(f3.len(), 3 * 4);
        assert_eq!(f3[4].case, "Ellipsoid1");
    }

    #[test]
    fn seeds_are_fixed_functions_of_the_coordinates() {
        assert_eq!(draw_seed(2018, 0, 0), draw_seed(2018, 0, 0));
        assert_ne!(draw_seed(2018, 0, 1), draw_seed(2018, 1, 0));
        assert_ne!(draw_seed(2018, 0, 0), draw_seed(2019, 0, 0));
        // A fixed value, so that a change of the mixing function is noticed.
        assert_eq!(splitmix(0), 0xE220_A839_7B1D_CDAF);
    }
}
