//! Trials: the enumeration of an experiment into independent runs, their
//! seeds, and running one.

use crate::ExperimentError;
use crate::realism::{JointAdaptationSpec, JointMode};
use crate::spec::{Cases, Experiment};
use nac_control::{
    Adaptation, AdaptationLaw, AdaptiveController, ClosedLoop, ControlError, FinishedLoop, Plant, SimOutcome,
    perturbed_estimate, simulate, simulate_stream,
};
use nac_multibody::{JointParams, Model, SignFunction};
use rand::SeedableRng;
use std::cell::RefCell;
use std::collections::HashMap;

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
#[derive(Clone, Debug)]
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
    joint_adaptation: Option<&JointAdaptationSpec>,
    case: &CaseInfo,
    law: AdaptationLaw,
    inv_gamma: f64,
    mult: f64,
    mode: JointMode,
) -> f64 {
    let Some(spec) = joint_adaptation.filter(|_| mode == JointMode::Adapted) else { return 0.0 };
    match (case.joint_gain, spec.inv_gamma.get(law.name())) {
        (Some(m), _) => inv_gamma * m,
        (None, Some(g)) => g * mult,
        (None, None) => inv_gamma,
    }
}

/// The trials of an experiment as a function of their index, without
/// listing them: the order is case, then gain multiplier, then draw, then
/// joint mode (if the experiment compares several), then law, and trial
/// `i` is computed from `i` alone ([`TrialSpace::trial`]), so a sweep of any
/// size runs in memory that does not grow with it.
///
/// With `A` adaptive laws and `N` (0 or 1) without adaptation, `M` joint
/// modes, `D` draws and `G` gain multipliers, a case holds
/// `D M (A + N)` trials at the first multiplier and `D M A` at each other
/// one (a law without adaptation has no gain to vary).
#[derive(Clone, Debug)]
pub struct TrialSpace {
    seed: u64,
    cases: Vec<CaseInfo>,
    grid: Vec<f64>,
    inv_gamma: Vec<f64>,
    laws: Vec<AdaptationLaw>,
    adaptive: Vec<AdaptationLaw>,
    modes: Vec<JointMode>,
    joint_adaptation: Option<JointAdaptationSpec>,
    draws: usize,
    /// Trials of a case at the first multiplier, and at each other one.
    first_block: usize,
    other_block: usize,
    per_case: usize,
    len: usize,
}

impl TrialSpace {
    /// The trial space of `exp`.
    ///
    /// # Errors
    /// [`ExperimentError::Invalid`] for unknown law names or joint modes;
    /// [`ExperimentError::TooManyTrials`] if the number of trials does not
    /// fit the index type (`usize`).
    pub fn new(exp: &Experiment) -> Result<Self, ExperimentError> {
        let laws = exp.adaptation_laws()?;
        let modes = match &exp.joint_adaptation {
            Some(j) => j
                .parsed_modes()
                .map_err(|message| ExperimentError::Invalid { experiment: exp.name.clone(), message })?,
            None => vec![JointMode::None],
        };
        let grid = exp.gains.grid.clone().unwrap_or_else(|| vec![1.0]);
        let adaptive: Vec<AdaptationLaw> = laws.iter().copied().filter(|&l| l != AdaptationLaw::NoAdaptation).collect();
        let cases = cases(exp);
        let overflow = || ExperimentError::TooManyTrials {
            experiment: exp.name.clone(),
            detail: format!(
                "{} cases x {} gain multipliers x {} draws x {} joint modes x {} laws",
                cases.len(),
                grid.len(),
                exp.draws,
                modes.len(),
                laws.len()
            ),
        };
        let dm = exp.draws.checked_mul(modes.len()).ok_or_else(overflow)?;
        let first_block = dm.checked_mul(laws.len()).ok_or_else(overflow)?;
        let other_block = dm.checked_mul(adaptive.len()).ok_or_else(overflow)?;
        let per_case = other_block
            .checked_mul(grid.len().saturating_sub(1))
            .and_then(|x| x.checked_add(first_block))
            .ok_or_else(overflow)?;
        let len = per_case.checked_mul(cases.len()).ok_or_else(overflow)?;
        let inv_gamma = laws.iter().map(|&l| exp.inv_gamma(l)).collect();
        Ok(Self {
            seed: exp.seed,
            cases,
            grid,
            inv_gamma,
            laws,
            adaptive,
            modes,
            joint_adaptation: exp.joint_adaptation.clone(),
            draws: exp.draws,
            first_block,
            other_block,
            per_case,
            len,
        })
    }

    /// The number of trials.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there is no trial.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Trial `index`, or `None` past the end.
    pub fn trial(&self, index: usize) -> Option<Trial> {
        if index >= self.len {
            return None;
        }
        let case_index = index / self.per_case;
        let mut r = index % self.per_case;
        // (gain multiplier, the laws of its block)
        let (g, laws) = if r < self.first_block {
            (0, &self.laws)
        } else {
            r -= self.first_block;
            (1 + r / self.other_block, &self.adaptive)
        };
        if g > 0 {
            r %= self.other_block;
        }
        let per_draw = self.modes.len() * laws.len();
        let draw = r / per_draw;
        let mode = self.modes[r % per_draw / laws.len()];
        let law = laws[r % laws.len()];
        debug_assert!(draw < self.draws);
        let adaptive = law != AdaptationLaw::NoAdaptation;
        let base = self.inv_gamma[self.laws.iter().position(|&l| l == law).expect("a law of the experiment")];
        let inv_gamma = if adaptive { base * self.grid[g] } else { 0.0 };
        // Without adaptation an "adapted" guess is only held.
        let joint_mode = if mode == JointMode::Adapted && !adaptive { JointMode::Fixed } else { mode };
        let case = &self.cases[case_index];
        Some(Trial {
            index,
            case_index,
            case: case.label.clone(),
            sigma: case.sigma,
            law,
            inv_gamma,
            draw,
            seed: draw_seed(self.seed, case.seed_case, draw),
            joint_mode,
            noise_deg: case.noise_deg,
            delay_ticks: case.delay_ticks,
            joint_inv_gamma: joint_gain(self.joint_adaptation.as_ref(), case, law, inv_gamma, self.grid[g], joint_mode),
        })
    }
}

/// Every trial of `exp`, in the order of [`TrialSpace`] (a list: for small
/// experiments and tests; sweeps use [`TrialSpace::trial`]).
///
/// # Errors
/// As [`TrialSpace::new`].
pub fn enumerate(exp: &Experiment) -> Result<Vec<Trial>, ExperimentError> {
    let space = TrialSpace::new(exp)?;
    Ok((0..space.len()).filter_map(|i| space.trial(i)).collect())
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

/// A loop set up to run, with what the caller keeps of it, or why it could
/// not be set up.
pub(crate) type LoopSetup<M> = Result<(ClosedLoop, M), ExperimentError>;

/// Streams closed loops through the batched simulator
/// ([`nac_control::simulate_stream`], `width` lanes, each refilled as its
/// loop ends, each lane bit-identical to the loop alone): `next` gives a
/// position with its loop and what the caller keeps of it, or the error of
/// a loop that could not be set up; `done` takes every position's loop
/// back (or the error) with what was kept, as soon as it ends.
///
/// # Errors
/// As `simulate_stream`: a width it is not compiled for (then no loop is
/// taken).
pub(crate) fn stream_loops<M>(
    width: usize,
    next: &mut dyn FnMut() -> Option<(usize, LoopSetup<M>)>,
    done: &mut dyn FnMut(usize, Result<(FinishedLoop, M), ExperimentError>),
    describe: &dyn Fn(&M, ControlError) -> ExperimentError,
) -> Result<(), ControlError> {
    let kept: RefCell<HashMap<usize, M>> = RefCell::new(HashMap::new());
    let done = RefCell::new(done);
    let mut source = || {
        while let Some((pos, setup)) = next() {
            match setup {
                Ok((lp, m)) => {
                    kept.borrow_mut().insert(pos, m);
                    return Some((pos, lp));
                }
                Err(e) => (done.borrow_mut())(pos, Err(e)),
            }
        }
        None
    };
    let mut sink = |pos: usize, result: Result<FinishedLoop, ControlError>| {
        let m = kept.borrow_mut().remove(&pos).expect("a loop comes back from the stream once");
        let out = match result {
            Ok(f) => Ok((f, m)),
            Err(e) => Err(describe(&m, e)),
        };
        (done.borrow_mut())(pos, out);
    };
    simulate_stream(width, &mut source, &mut sink)
}

struct TrialSetup {
    sim: ClosedLoop,
    redraws: usize,
}

fn trial_error(exp: &Experiment, trial: &Trial, message: String) -> ExperimentError {
    ExperimentError::Trial { experiment: exp.name.clone(), trial: trial.index, message }
}

/// Builds one trial's plant, controller, reference and settings.
fn setup(exp: &Experiment, robot: &Model, trial: &Trial) -> Result<TrialSetup, ExperimentError> {
    let fail = |message: String| trial_error(exp, trial, message);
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
    let reference = exp.reference();
    Ok(TrialSetup { sim: ClosedLoop { plant, controller, reference, config }, redraws })
}

/// Runs one trial to completion (or divergence).
///
/// # Errors
/// [`ExperimentError::Trial`] if the controller cannot be set up.
pub fn run_trial(exp: &Experiment, robot: &Model, trial: &Trial) -> Result<TrialOutput, ExperimentError> {
    let TrialSetup { sim: ClosedLoop { mut plant, mut controller, reference, config }, redraws } =
        setup(exp, robot, trial)?;
    let outcome = simulate(&mut plant, &mut controller, &reference, &config)
        .map_err(|e| trial_error(exp, trial, e.to_string()))?;
    Ok(TrialOutput { trial: trial.clone(), outcome, redraws })
}

/// Runs the trials `next` hands out (each with its position) on the
/// batched simulator, `width` lanes (one of [`nac_control::LANE_WIDTHS`])
/// refilled as trials end, and hands each position's output to `done` as
/// soon as its trial ends; output for output what [`run_trial`] gives the
/// trial (only `wall_seconds` differs: the time its lane held it, shared
/// by the lanes).
///
/// Every setting of the scalar path is supported, and every error reads
/// as there: a trial that cannot be set up gets its setup error, one that
/// cannot share the batch (another rate or structure) runs alone. A width
/// the batched simulator is not compiled for is an error for every trial,
/// never a silent fall-back.
pub fn run_stream(
    width: usize,
    exp: &Experiment,
    robot: &Model,
    next: &mut dyn FnMut() -> Option<(usize, Trial)>,
    done: &mut dyn FnMut(usize, Result<TrialOutput, ExperimentError>),
) {
    let mut source =
        || next().map(|(pos, trial)| (pos, setup(exp, robot, &trial).map(|s| (s.sim, (trial, s.redraws)))));
    let mut sink = |pos, result: Result<(FinishedLoop, (Trial, usize)), ExperimentError>| {
        done(pos, result.map(|(f, (trial, redraws))| TrialOutput { trial, outcome: f.outcome, redraws }))
    };
    let describe = |(trial, _): &(Trial, usize), e: ControlError| trial_error(exp, trial, e.to_string());
    if stream_loops(width, &mut source, &mut sink, &describe).is_err() {
        let message = crate::runner::unsupported_width_message(width);
        while let Some((pos, trial)) = next() {
            done(pos, Err(trial_error(exp, &trial, message.clone())));
        }
    }
}

/// [`run_stream`] over `trials`, the outputs in their order.
pub fn run_batch(
    width: usize,
    exp: &Experiment,
    robot: &Model,
    trials: &[Trial],
) -> Vec<Result<TrialOutput, ExperimentError>> {
    let mut outputs: Vec<Option<Result<TrialOutput, ExperimentError>>> = (0..trials.len()).map(|_| None).collect();
    let mut given = trials.iter().cloned().enumerate();
    run_stream(width, exp, robot, &mut || given.next(), &mut |pos, out| outputs[pos] = Some(out));
    outputs.into_iter().map(|o| o.expect("every trial given to the stream comes back")).collect()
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

    /// The enumeration as nested loops, written out independently of
    /// `TrialSpace`'s index arithmetic.
    fn listed(exp: &Experiment) -> Vec<Trial> {
        let laws = exp.adaptation_laws().unwrap();
        let modes = exp.joint_adaptation.as_ref().map_or(vec![JointMode::None], |j| j.parsed_modes().unwrap());
        let grid = exp.gains.grid.clone().unwrap_or_else(|| vec![1.0]);
        let mut out = Vec::new();
        for (case_index, case) in cases(exp).iter().enumerate() {
            for (g, mult) in grid.iter().enumerate() {
                for draw in 0..exp.draws {
                    for &mode in &modes {
                        for &law in &laws {
                            let adaptive = law != AdaptationLaw::NoAdaptation;
                            if !adaptive && g > 0 {
                                continue;
                            }
                            let joint_mode =
                                if mode == JointMode::Adapted && !adaptive { JointMode::Fixed } else { mode };
                            out.push(Trial {
                                index: out.len(),
                                case_index,
                                case: case.label.clone(),
                                sigma: case.sigma,
                                law,
                                inv_gamma: if adaptive { exp.inv_gamma(law) * mult } else { 0.0 },
                                draw,
                                seed: draw_seed(exp.seed, case.seed_case, draw),
                                joint_mode,
                                noise_deg: case.noise_deg,
                                delay_ticks: case.delay_ticks,
                                joint_inv_gamma: joint_gain(
                                    exp.joint_adaptation.as_ref(),
                                    case,
                                    law,
                                    if adaptive { exp.inv_gamma(law) * mult } else { 0.0 },
                                    *mult,
                                    joint_mode,
                                ),
                            });
                        }
                    }
                }
            }
        }
        out
    }

    #[test]
    fn trials_computed_from_their_index_are_the_listed_ones() {
        let mut exps: Vec<Experiment> = paper::BUILT_IN.iter().map(|n| paper::built_in(n).unwrap()).collect();
        // A grid whose first multiplier is not 1, and only the law without adaptation.
        let mut g = paper::gains();
        g.gains.grid = Some(vec![0.5, 2.0, 3.0]);
        g.draws = 3;
        exps.push(g.clone());
        g.laws = vec!["no-adaptation".into()];
        exps.push(g);
        // Joint modes (no-adaptation's "adapted" becomes "fixed").
        let mut j = paper::fig1();
        j.draws = 2;
        j.joint_adaptation = Some(crate::realism::JointAdaptationSpec {
            modes: vec!["none".into(), "fixed".into(), "adapted".into()],
            guess: crate::realism::JointValues::default(),
            adapt: vec!["armature".into()],
            inv_gamma: Default::default(),
            sign_velocity: 0.01,
        });
        exps.push(j);
        for exp in exps {
            let space = TrialSpace::new(&exp).unwrap();
            let want = listed(&exp);
            assert_eq!(space.len(), want.len(), "{}", exp.name);
            for (i, t) in want.iter().enumerate() {
                assert_eq!(space.trial(i).as_ref(), Some(t), "{} trial {i}", exp.name);
            }
            assert!(space.trial(want.len()).is_none());
        }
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
