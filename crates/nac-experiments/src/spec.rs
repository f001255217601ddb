//! Experiments as data: a value a user can build, change and save as TOML.

use crate::ExperimentError;
use crate::realism::{JointAdaptationSpec, PlantSpec};
use nac_control::{AdaptationLaw, ComputedTorqueGains, ControlLaw, Integrator, Payload, SimConfig, SlotineLiGains};
use nac_multibody::Model;
use nac_spatial::{Se3, Vec3};
use nac_spd::Shape;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// One experiment of the study: a robot, a controller, a set of adaptation
/// laws, a trajectory, the cases to sweep (noise levels or payloads), how
/// many random draws per case, and simulation settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Experiment {
    /// Name; also the output folder.
    pub name: String,
    /// What it shows.
    #[serde(default)]
    pub description: String,
    /// Seed of every random draw (noise on the initial estimate).
    pub seed: u64,
    /// The robot's URDF file; a relative path is taken from the workspace root.
    pub robot: String,
    /// Adaptation laws by name (`no-adaptation`, `euclidean`, `const-pullback`,
    /// `natural`, `natural-exact-inverse`, `natural-retraction`).
    pub laws: Vec<String>,
    /// Random draws per case.
    pub draws: usize,
    /// Which links are adapted.
    pub adapted: Adapted,
    /// The controller.
    pub controller: ControllerSpec,
    /// The desired trajectory.
    pub trajectory: TrajectorySpec,
    /// The cases swept.
    pub cases: Cases,
    /// Adaptation gains.
    #[serde(default)]
    pub gains: GainSpec,
    /// Simulation settings.
    #[serde(default)]
    pub sim: SimSpec,
    /// Record the instantaneous RMS every this many control ticks into
    /// `timeseries.csv` (none if absent).
    #[serde(default)]
    pub timeseries_every: Option<usize>,
    /// The plant beyond the paper's rigid bodies: joint friction and
    /// armature, torque limits, sensing, delay (all off by default).
    #[serde(default, skip_serializing_if = "PlantSpec::is_ideal")]
    pub plant: PlantSpec,
    /// Adaptation of the joint parameters (absent: links only, as in the paper).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_adaptation: Option<JointAdaptationSpec>,
}

/// Which links are adapted.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Adapted {
    /// Every link (paper sec. V-A).
    All,
    /// The last link only (paper sec. V-B, unknown payload).
    Last,
    /// These body indices (0 = nearest the base).
    Links(Vec<usize>),
}

/// The controller.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ControllerSpec {
    /// Slotine-Li with Remark 1's gains (`K = lambda M_hat`, `Lambda = lambda 1`).
    SlotineLi {
        /// `lambda` (1/s); paper 10.
        lambda: f64,
    },
    /// Adaptive computed torque with `Kp = kp 1`, `Kv = kv 1`, `Q = 1`.
    ComputedTorque {
        /// Position gain (1/s^2).
        kp: f64,
        /// Velocity gain (1/s).
        kv: f64,
    },
}

/// The desired trajectory: every joint follows `A_k (cos(2 pi t / T) - 1)`
/// in round `k`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrajectorySpec {
    /// Period `T` of a round (s).
    pub period: f64,
    /// Amplitude of each round (rad).
    pub amplitudes: Vec<f64>,
    /// Per-joint shape for robots with joint limits (absent: every joint
    /// follows `A_k (cos - 1)` from `q = 0`, as in the paper). See
    /// [`crate::robots::shape_for_limits`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joints: Option<TrajectoryJoints>,
}

/// Joint `i` follows `offset_i + scale_i A_k (cos(2 pi t / T) - 1)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrajectoryJoints {
    /// Scale of each joint's amplitude (0 < scale <= 1 in our shapes).
    pub scale: Vec<f64>,
    /// Start (and top) position of each joint (rad or m).
    pub offset: Vec<f64>,
}

/// The cases an experiment sweeps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Cases {
    /// Noise levels of the initial estimate (paper sec. V-A):
    /// `phi_hat_i(0) = phi_i (1 + eps_i)`, `eps_i` truncated Gaussian.
    Noise {
        /// The standard deviations `sigma`.
        sigmas: Vec<f64>,
    },
    /// Unknown payloads on the last link (paper sec. V-B). The estimate of
    /// the adapted links is the truth without payload plus `guess`.
    Payload {
        /// The frame the payloads and the guess are placed in.
        frame: String,
        /// The initial guess of the load.
        guess: PayloadSpec,
        /// The true loads, one case each.
        payloads: Vec<PayloadSpec>,
    },
    /// Encoder noise levels (a robustness sweep), at one noise level `sigma`
    /// of the initial estimate; needs a `plant.sensing` section (its noise is
    /// replaced by each level). Every level uses the same draws.
    Sensing {
        /// Noise of the initial estimate.
        sigma: f64,
        /// Standard deviations of the encoder noise (deg).
        noise_deg: Vec<f64>,
    },
    /// Control delays (a robustness sweep), at one noise level `sigma` of the
    /// initial estimate. Every delay uses the same draws.
    Delay {
        /// Noise of the initial estimate.
        sigma: f64,
        /// Delays in whole control ticks (>= 0).
        ticks: Vec<i64>,
    },
    /// The gain of the joint parameters, as multiples of each law's own
    /// `1/gamma` (1: one gain for links and joints), at one noise level
    /// `sigma`; needs `joint_adaptation`. Every multiple uses the same draws.
    JointGain {
        /// Noise of the initial estimate.
        sigma: f64,
        /// Multiples of the law's gain (> 0).
        multipliers: Vec<f64>,
    },
}

/// A uniform solid payload.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadSpec {
    /// Name of the case (e.g. `Ellipsoid2`).
    pub name: String,
    /// Mass (kg).
    pub mass: f64,
    /// Shape.
    pub shape: ShapeSpec,
    /// Position of its centre in the frame (m).
    pub center: [f64; 3],
    /// Orientation of its axes in the frame, URDF roll-pitch-yaw (rad).
    #[serde(default)]
    pub rpy: [f64; 3],
}

/// A shape (mirrors `nac_spd::Shape`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ShapeSpec {
    /// Solid sphere.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// Solid ellipsoid.
    Ellipsoid {
        /// Semi-axes along x, y, z (m).
        semi_axes: [f64; 3],
    },
    /// Solid box.
    Box {
        /// Side lengths (m).
        sides: [f64; 3],
    },
    /// Solid cylinder along z.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Length (m).
        length: f64,
    },
}

impl From<ShapeSpec> for Shape {
    fn from(s: ShapeSpec) -> Shape {
        match s {
            ShapeSpec::Sphere { radius } => Shape::Sphere { radius },
            ShapeSpec::Ellipsoid { semi_axes } => Shape::Ellipsoid { semi_axes },
            ShapeSpec::Box { sides } => Shape::Box { sides },
            ShapeSpec::Cylinder { radius, length } => Shape::Cylinder { radius, length },
        }
    }
}

impl PayloadSpec {
    /// The payload placed in `frame`.
    pub fn to_payload(&self, frame: &str) -> Payload {
        Payload {
            name: self.name.clone(),
            shape: self.shape.into(),
            mass: self.mass,
            pose: Se3::from_xyz_rpy(Vec3::from(self.center), Vec3::from(self.rpy)),
            frame: frame.to_string(),
        }
    }
}

/// Adaptation gains.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GainSpec {
    /// `1/gamma` per law name, overriding the paper's values.
    #[serde(default)]
    pub inv_gamma: BTreeMap<String, f64>,
    /// If present, every adaptive law is run at each of these multiples of
    /// its `1/gamma` (the gain-sensitivity study); no-adaptation runs once.
    #[serde(default)]
    pub grid: Option<Vec<f64>>,
}

/// Simulation settings (paper sec. V by default).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimSpec {
    /// Forward-dynamics rate (Hz).
    pub plant_rate: f64,
    /// Controller and adaptation rate (Hz).
    pub control_rate: f64,
    /// `semi-implicit-euler` or `rk4`.
    pub integrator: String,
    /// Tracking-error bound beyond which a trial is stopped as diverged (deg).
    pub max_tracking_error_deg: f64,
}

impl Default for SimSpec {
    fn default() -> Self {
        let d = SimConfig::default();
        Self {
            plant_rate: d.plant_rate,
            control_rate: d.control_rate,
            integrator: d.integrator.name().to_string(),
            max_tracking_error_deg: d.max_tracking_error.to_degrees(),
        }
    }
}

/// Reads and parses a TOML file (not yet validated).
///
/// # Errors
/// [`ExperimentError::Io`], or [`ExperimentError::BadToml`] with the
/// parser's line and column.
pub(crate) fn read_toml<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, ExperimentError> {
    let text = std::fs::read_to_string(path).map_err(crate::error::io(path))?;
    toml::from_str(&text).map_err(|e| ExperimentError::BadToml { path: path.to_path_buf(), message: e.to_string() })
}

impl Experiment {
    /// Reads an experiment from a TOML file.
    ///
    /// # Errors
    /// [`ExperimentError::Io`], [`ExperimentError::BadToml`] (with the
    /// parser's line and column), or [`ExperimentError::Invalid`].
    pub fn from_toml_file(path: &Path) -> Result<Self, ExperimentError> {
        let exp: Experiment = read_toml(path)?;
        exp.validate()?;
        Ok(exp)
    }

    /// The experiment as TOML text.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("experiments always serialise")
    }

    fn invalid(&self, message: impl Into<String>) -> ExperimentError {
        ExperimentError::Invalid { experiment: self.name.clone(), message: message.into() }
    }

    /// Checks every setting.
    ///
    /// # Errors
    /// [`ExperimentError::Invalid`] naming the setting at fault.
    pub fn validate(&self) -> Result<(), ExperimentError> {
        if self.name.is_empty() || !self.name.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_') {
            return Err(self.invalid(format!("name `{}` must be non-empty ASCII letters, digits, - or _", self.name)));
        }
        if self.laws.is_empty() {
            return Err(self.invalid("`laws` is empty"));
        }
        self.adaptation_laws()?;
        if self.draws == 0 {
            return Err(self.invalid("`draws` must be at least 1"));
        }
        let t = &self.trajectory;
        if !(t.period.is_finite() && t.period > 0.0) {
            return Err(self.invalid(format!("trajectory period {} must be positive", t.period)));
        }
        if t.amplitudes.is_empty() || t.amplitudes.iter().any(|a| !a.is_finite()) {
            return Err(self.invalid("trajectory `amplitudes` must be a non-empty list of numbers"));
        }
        if let Some(j) = &t.joints
            && (j.scale.len() != j.offset.len() || j.scale.iter().chain(&j.offset).any(|x| !x.is_finite()))
        {
            return Err(self.invalid(format!(
                "`trajectory.joints`: scale ({} values) and offset ({} values) must be lists of finite numbers of the same length",
                j.scale.len(),
                j.offset.len()
            )));
        }
        match &self.cases {
            Cases::Noise { sigmas } => {
                if sigmas.is_empty() || sigmas.iter().any(|s| !(s.is_finite() && *s >= 0.0)) {
                    return Err(self
                        .invalid(format!("noise levels {sigmas:?} must be a non-empty list of non-negative numbers")));
                }
            }
            Cases::Payload { payloads, guess, .. } => {
                if payloads.is_empty() {
                    return Err(self.invalid("`payloads` is empty"));
                }
                if self.draws != 1 {
                    return Err(self.invalid(format!(
                        "payload cases are not random: `draws` must be 1, not {} (the trials would be identical)",
                        self.draws
                    )));
                }
                for p in payloads.iter().chain(std::iter::once(guess)) {
                    Shape::from(p.shape)
                        .params(p.mass)
                        .map_err(|e| self.invalid(format!("payload `{}`: {e}", p.name)))?;
                }
            }
            Cases::Sensing { sigma, noise_deg } => {
                self.check_sigma(*sigma)?;
                if noise_deg.is_empty() || noise_deg.iter().any(|s| !(s.is_finite() && *s >= 0.0)) {
                    return Err(self.invalid(format!(
                        "encoder noise levels {noise_deg:?} must be a non-empty list of finite non-negative numbers"
                    )));
                }
                if self.plant.sensing.is_none() {
                    return Err(self.invalid("noise cases need a `plant.sensing` section"));
                }
            }
            Cases::Delay { sigma, ticks } => {
                self.check_sigma(*sigma)?;
                if ticks.is_empty() {
                    return Err(self.invalid("`ticks` is empty"));
                }
                if let Some(t) = ticks.iter().find(|t| **t < 0) {
                    return Err(self.invalid(format!("delay {t} ticks: a delay must be non-negative")));
                }
            }
            Cases::JointGain { sigma, multipliers } => {
                self.check_sigma(*sigma)?;
                if multipliers.is_empty() || multipliers.iter().any(|m| !(m.is_finite() && *m > 0.0)) {
                    return Err(self.invalid(format!(
                        "joint gain multipliers {multipliers:?} must be a non-empty list of positive numbers"
                    )));
                }
                if self.joint_adaptation.is_none() {
                    return Err(self.invalid("joint gain cases need a `joint_adaptation` section"));
                }
            }
        }
        self.plant.validate().map_err(|e| self.invalid(e))?;
        if let Some(j) = &self.joint_adaptation {
            j.validate().map_err(|e| self.invalid(e))?;
        }
        for (law, g) in &self.gains.inv_gamma {
            if AdaptationLaw::from_name(law).is_none() {
                return Err(self.invalid(format!("gain given for unknown law `{law}`")));
            }
            if !(g.is_finite() && *g >= 0.0) {
                return Err(self.invalid(format!("1/gamma of `{law}` is {g}; must be non-negative")));
            }
        }
        if let Some(grid) = &self.gains.grid
            && (grid.is_empty() || grid.iter().any(|m| !(m.is_finite() && *m > 0.0)))
        {
            return Err(self.invalid("gain `grid` must be a non-empty list of positive multipliers"));
        }
        match self.controller {
            ControllerSpec::SlotineLi { lambda } if !(lambda.is_finite() && lambda > 0.0) => {
                return Err(self.invalid(format!("controller lambda {lambda} must be positive")));
            }
            ControllerSpec::ComputedTorque { kp, kv }
                if !(kp > 0.0 && kv > 0.0 && kp.is_finite() && kv.is_finite()) =>
            {
                return Err(self.invalid(format!("computed-torque gains kp = {kp}, kv = {kv} must be positive")));
            }
            _ => {}
        }
        self.sim_config()?;
        if self.timeseries_every == Some(0) {
            return Err(self.invalid("`timeseries_every` must be at least 1"));
        }
        Ok(())
    }

    fn check_sigma(&self, sigma: f64) -> Result<(), ExperimentError> {
        if sigma.is_finite() && sigma >= 0.0 {
            Ok(())
        } else {
            Err(self.invalid(format!("noise level sigma {sigma} must be finite and non-negative")))
        }
    }

    /// Whether the experiment uses any feature beyond the paper's setting
    /// (then its `trials.csv` has the extra columns of
    /// [`crate::TRIALS_EXTRA_COLUMNS`]).
    pub fn is_realistic(&self) -> bool {
        !self.plant.is_ideal()
            || self.joint_adaptation.is_some()
            || matches!(self.cases, Cases::Sensing { .. } | Cases::Delay { .. } | Cases::JointGain { .. })
    }

    /// Checks the settings that depend on the robot: lengths of per-joint
    /// lists, and joint parameters (errors name the joint).
    ///
    /// # Errors
    /// [`ExperimentError::Invalid`].
    pub fn validate_for(&self, robot: &Model) -> Result<(), ExperimentError> {
        if let Some(j) = &self.trajectory.joints
            && j.scale.len() != robot.nv()
        {
            return Err(self.invalid(format!(
                "`trajectory.joints` has {} values per list, the robot `{}` has {} joints",
                j.scale.len(),
                robot.name(),
                robot.nv()
            )));
        }
        let mut m = robot.clone();
        if let Some(j) = &self.plant.joints {
            j.apply(&mut m, "plant.joints").map_err(|e| self.invalid(e))?;
        }
        if let Some(j) = &self.joint_adaptation {
            j.guess.apply(&mut m, "joint_adaptation.guess").map_err(|e| self.invalid(e))?;
        }
        if let Some(limits) = self.plant.limits(robot).map_err(|e| self.invalid(e))? {
            let mut plant = nac_control::Plant::new(robot.clone(), nac_control::Integrator::SemiImplicitEuler);
            plant.set_torque_limits(Some(&limits)).map_err(|e| self.invalid(format!("`plant.torque_limits`: {e}")))?;
        }
        Ok(())
    }

    /// The adaptation laws, parsed.
    ///
    /// # Errors
    /// [`ExperimentError::Invalid`] for an unknown name.
    pub fn adaptation_laws(&self) -> Result<Vec<AdaptationLaw>, ExperimentError> {
        self.laws
            .iter()
            .map(|l| {
                AdaptationLaw::from_name(l).ok_or_else(|| {
                    self.invalid(format!(
                        "unknown law `{l}` (known: no-adaptation, euclidean, const-pullback, natural, natural-exact-inverse, natural-retraction)"
                    ))
                })
            })
            .collect()
    }

    /// The base `1/gamma` of a law: the override, or the paper's value.
    pub fn inv_gamma(&self, law: AdaptationLaw) -> f64 {
        self.gains.inv_gamma.get(law.name()).copied().unwrap_or_else(|| law.paper_inv_gamma())
    }

    /// The simulator settings.
    ///
    /// # Errors
    /// [`ExperimentError::Invalid`] for an unknown integrator or bad rates.
    pub fn sim_config(&self) -> Result<SimConfig, ExperimentError> {
        let s = &self.sim;
        let integrator = Integrator::from_name(&s.integrator).ok_or_else(|| {
            self.invalid(format!("unknown integrator `{}` (known: semi-implicit-euler, rk4)", s.integrator))
        })?;
        if !(s.control_rate > 0.0 && s.plant_rate >= s.control_rate && s.plant_rate.is_finite()) {
            return Err(
                self.invalid(format!("rates plant {} Hz, control {} Hz are not usable", s.plant_rate, s.control_rate))
            );
        }
        let ratio = s.plant_rate / s.control_rate;
        if (ratio - ratio.round()).abs() > 1e-9 * ratio {
            return Err(self.invalid("the plant rate must be an integer multiple of the control rate"));
        }
        if s.max_tracking_error_deg.is_nan() || s.max_tracking_error_deg <= 0.0 {
            return Err(self.invalid("`max_tracking_error_deg` must be positive"));
        }
        Ok(SimConfig {
            plant_rate: s.plant_rate,
            control_rate: s.control_rate,
            integrator,
            max_tracking_error: s.max_tracking_error_deg.to_radians(),
            record_every: self.timeseries_every,
            sensing: None,
            delay_ticks: 0,
        })
    }

    /// The desired trajectory.
    pub fn reference(&self) -> nac_control::Reference {
        let t = &self.trajectory;
        match &t.joints {
            None => nac_control::Reference::Rounds { period: t.period, amplitudes: t.amplitudes.clone() },
            Some(j) => nac_control::Reference::ScaledRounds {
                period: t.period,
                amplitudes: t.amplitudes.clone(),
                scale: j.scale.clone(),
                offset: j.offset.clone(),
            },
        }
    }

    /// The control law.
    pub fn control_law(&self, n: usize) -> ControlLaw {
        match self.controller {
            ControllerSpec::SlotineLi { lambda } => ControlLaw::SlotineLi(SlotineLiGains::Remark1 { lambda }),
            ControllerSpec::ComputedTorque { kp, kv } => {
                ControlLaw::ComputedTorque(ComputedTorqueGains { kp: vec![kp; n], kv: vec![kv; n], q_weights: None })
            }
        }
    }

    /// The adapted body indices for a model with `n` bodies.
    ///
    /// # Errors
    /// [`ExperimentError::Invalid`] for an index out of range.
    pub fn adapted_links(&self, n: usize) -> Result<Vec<usize>, ExperimentError> {
        match &self.adapted {
            Adapted::All => Ok((0..n).collect()),
            Adapted::Last => Ok(vec![n - 1]),
            Adapted::Links(l) => {
                if let Some(b) = l.iter().enumerate().find_map(|(k, b)| l[..k].contains(b).then_some(*b)) {
                    return Err(self.invalid(format!("adapted link {b} is listed twice")));
                }
                if let Some(b) = l.iter().find(|&&b| b >= n) {
                    return Err(self.invalid(format!("adapted link {b} does not exist (the robot has {n})")));
                }
                Ok(l.clone())
            }
        }
    }
}
