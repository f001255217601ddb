//! The parts of an experiment beyond the paper's idealised setting (issue
//! 8): joint armature and friction in the plant, torque saturation,
//! encoder quantisation and noise with an estimated velocity, a control
//! delay, and adaptation of the joint parameters. All are off by default;
//! an experiment without them serialises exactly as before, so the paper's
//! experiments and their output folders are unchanged.

use nac_control::{Adaptation, AdaptationLaw, JointParamSelection, PlantFriction, Sensing};
use nac_multibody::{JointParams, Model};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A value per joint: one number for every joint, or a list with one entry
/// per joint (in the model's joint order).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PerJoint {
    /// The same value for every joint.
    All(f64),
    /// One value per joint.
    Each(Vec<f64>),
}

impl Default for PerJoint {
    fn default() -> Self {
        PerJoint::All(0.0)
    }
}

impl PerJoint {
    /// The value of joint `j`.
    pub fn get(&self, j: usize) -> f64 {
        match self {
            PerJoint::All(x) => *x,
            PerJoint::Each(v) => v[j],
        }
    }

    fn check_len(&self, what: &str, n: usize) -> Result<(), String> {
        match self {
            PerJoint::Each(v) if v.len() != n => {
                Err(format!("`{what}` has {} entries, the robot has {n} joints", v.len()))
            }
            _ => Ok(()),
        }
    }
}

/// Armature and friction per joint.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointValues {
    /// Reflected rotor inertia `Ia` (kg m^2).
    #[serde(default)]
    pub armature: PerJoint,
    /// Viscous friction `Fv` (N m s/rad).
    #[serde(default)]
    pub viscous: PerJoint,
    /// Coulomb friction `Fc` (N m).
    #[serde(default)]
    pub coulomb: PerJoint,
}

impl JointValues {
    /// The parameters of joint `j`.
    pub fn params(&self, j: usize) -> JointParams {
        JointParams { armature: self.armature.get(j), viscous: self.viscous.get(j), coulomb: self.coulomb.get(j) }
    }

    /// Sets every joint of `model` to these values.
    ///
    /// # Errors
    /// A message naming the joint for a wrong length, or a negative or
    /// non-finite value.
    pub fn apply(&self, model: &mut Model, what: &str) -> Result<(), String> {
        let n = model.nv();
        self.armature.check_len(&format!("{what}.armature"), n)?;
        self.viscous.check_len(&format!("{what}.viscous"), n)?;
        self.coulomb.check_len(&format!("{what}.coulomb"), n)?;
        for j in 0..n {
            model.set_joint_params(j, self.params(j)).map_err(|e| format!("`{what}`: {e}"))?;
        }
        Ok(())
    }
}

/// Torque limits of the plant.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum TorqueLimits {
    /// `"none"` or `"urdf"` (the URDF `<limit effort>` of each joint).
    Named(String),
    /// One limit per joint (N m), or one for all.
    Values(PerJoint),
    /// No limits (the default).
    #[default]
    #[serde(skip)]
    Off,
}

/// Encoder settings (the noise level can also be swept, see
/// [`crate::Cases::Sensing`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensingSpec {
    /// Encoder resolution at the joint (deg per count; 0: none).
    #[serde(default)]
    pub resolution_deg: f64,
    /// Standard deviation of the position noise (deg).
    #[serde(default)]
    pub noise_deg: f64,
    /// Cutoff of the first-order filter on the finite-difference velocity (Hz).
    pub velocity_cutoff_hz: f64,
}

/// The smooth Coulomb-Stribeck law of the plant (`nac_control::PlantFriction`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionLawSpec {
    /// Width of the smooth sign (rad/s).
    pub sign_velocity: f64,
    /// Breakaway-to-Coulomb ratio (>= 1).
    #[serde(default = "one")]
    pub stiction_ratio: f64,
    /// Stribeck velocity (rad/s).
    #[serde(default = "tenth")]
    pub stribeck_velocity: f64,
}

fn one() -> f64 {
    1.0
}

fn tenth() -> f64 {
    0.1
}

/// The plant beyond the paper's rigid bodies.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantSpec {
    /// The true joint parameters (replace the URDF's `<dynamics>`); absent:
    /// as the URDF says.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joints: Option<JointValues>,
    /// The friction law; absent: `nac_control::PlantFriction::default()`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction_law: Option<FrictionLawSpec>,
    /// Actuator saturation.
    #[serde(default, skip_serializing_if = "is_off")]
    pub torque_limits: TorqueLimits,
    /// What the controller measures; absent: the true state.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensing: Option<SensingSpec>,
    /// Control delay in whole ticks (>= 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub delay_ticks: i64,
}

fn is_off(t: &TorqueLimits) -> bool {
    *t == TorqueLimits::Off
}

fn is_zero(x: &i64) -> bool {
    *x == 0
}

impl PlantSpec {
    /// Whether every feature is off (the paper's plant).
    pub fn is_ideal(&self) -> bool {
        *self == PlantSpec::default()
    }

    /// Checks what can be checked without the robot.
    ///
    /// # Errors
    /// A message naming the setting.
    pub fn validate(&self) -> Result<(), String> {
        if self.delay_ticks < 0 {
            return Err(format!(
                "`plant.delay_ticks` is {}; a delay must be a non-negative number of ticks",
                self.delay_ticks
            ));
        }
        if let Some(s) = &self.sensing {
            self.sensing_at(s.noise_deg, 0).map_err(|e| format!("`plant.sensing`: {e}"))?;
        }
        if let Some(f) = &self.friction_law {
            self.friction(f).validate().map_err(|e| format!("`plant.friction_law`: {e}"))?;
        }
        match &self.torque_limits {
            TorqueLimits::Named(s) if s != "none" && s != "urdf" => {
                Err(format!("`plant.torque_limits` = \"{s}\": expected \"none\", \"urdf\" or numbers"))
            }
            _ => Ok(()),
        }
    }

    fn friction(&self, f: &FrictionLawSpec) -> PlantFriction {
        PlantFriction {
            sign_velocity: f.sign_velocity,
            stiction_ratio: f.stiction_ratio,
            stribeck_velocity: f.stribeck_velocity,
        }
    }

    /// The plant's friction law.
    pub fn friction_law(&self) -> PlantFriction {
        self.friction_law.as_ref().map_or_else(PlantFriction::default, |f| self.friction(f))
    }

    /// The sensing of a trial with encoder noise `noise_deg` (deg) and noise
    /// stream `seed`, or `None` for ideal sensing.
    ///
    /// # Errors
    /// A message for bad settings.
    pub fn sensing_at(&self, noise_deg: f64, seed: u64) -> Result<Sensing, String> {
        let base = self.sensing.as_ref().ok_or("noise cases need a `plant.sensing` section")?;
        let s = Sensing {
            resolution: base.resolution_deg.to_radians(),
            noise_std: noise_deg.to_radians(),
            velocity_cutoff_hz: base.velocity_cutoff_hz,
            seed,
        };
        s.validate().map_err(|e| e.to_string())?;
        Ok(s)
    }

    /// The torque limits for `robot`, if any.
    ///
    /// # Errors
    /// A message for a wrong length.
    pub fn limits(&self, robot: &Model) -> Result<Option<Vec<f64>>, String> {
        let n = robot.nv();
        match &self.torque_limits {
            TorqueLimits::Off => Ok(None),
            TorqueLimits::Named(s) if s == "none" => Ok(None),
            TorqueLimits::Named(_) => Ok(Some((0..n).map(|j| robot.joint(j).limits.effort).collect())),
            TorqueLimits::Values(v) => {
                v.check_len("plant.torque_limits", n)?;
                Ok(Some((0..n).map(|j| v.get(j)).collect()))
            }
        }
    }
}

/// How a trial treats the joint parameters in its controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum JointMode {
    /// The estimate has no armature and no friction: nothing compensated.
    None,
    /// The estimate holds the guess, not adapted.
    Fixed,
    /// The estimate starts at the guess and is adapted.
    Adapted,
}

impl JointMode {
    /// `none`, `fixed`, `adapted` (the `joint_params` column).
    pub fn name(self) -> &'static str {
        match self {
            JointMode::None => "none",
            JointMode::Fixed => "fixed",
            JointMode::Adapted => "adapted",
        }
    }

    /// The mode with this name.
    pub fn from_name(s: &str) -> Option<Self> {
        [JointMode::None, JointMode::Fixed, JointMode::Adapted].into_iter().find(|m| m.name() == s)
    }
}

/// Adaptation of the joint parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointAdaptationSpec {
    /// The modes compared (`none`, `fixed`, `adapted`); every law runs in
    /// each (no-adaptation in `adapted` mode holds the guess: `fixed`).
    pub modes: Vec<String>,
    /// The initial estimate of the joint parameters (modes `fixed` and
    /// `adapted`); must be strictly positive where the natural or
    /// constant-pullback law adapts it.
    pub guess: JointValues,
    /// Which parameters are adapted (`armature`, `viscous`, `coulomb`).
    #[serde(default = "all_three")]
    pub adapt: Vec<String>,
    /// A separate `1/gamma_J` per law name; absent: the law's own gain
    /// (one gain for links and joints).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub inv_gamma: BTreeMap<String, f64>,
    /// Width of the controller's smooth sign `tanh(qd / w)` (rad/s).
    #[serde(default = "default_sign")]
    pub sign_velocity: f64,
}

fn all_three() -> Vec<String> {
    JointParams::NAMES.iter().map(|s| s.to_string()).collect()
}

fn default_sign() -> f64 {
    match nac_control::AdaptiveController::DEFAULT_FRICTION_SIGN {
        nac_multibody::SignFunction::Tanh { velocity_scale } => velocity_scale,
        nac_multibody::SignFunction::Discontinuous => 0.0,
    }
}

impl JointAdaptationSpec {
    /// The modes, parsed.
    ///
    /// # Errors
    /// A message for an unknown or repeated mode, or none.
    pub fn parsed_modes(&self) -> Result<Vec<JointMode>, String> {
        if self.modes.is_empty() {
            return Err("`joint_adaptation.modes` is empty".into());
        }
        let mut out = Vec::new();
        for m in &self.modes {
            let mode = JointMode::from_name(m)
                .ok_or_else(|| format!("unknown joint mode `{m}` (known: none, fixed, adapted)"))?;
            if out.contains(&mode) {
                return Err(format!("joint mode `{m}` is listed twice"));
            }
            out.push(mode);
        }
        Ok(out)
    }

    /// Which parameters are adapted.
    ///
    /// # Errors
    /// A message for an unknown name.
    pub fn selection(&self) -> Result<JointParamSelection, String> {
        let mut s = JointParamSelection { armature: false, viscous: false, coulomb: false };
        for a in &self.adapt {
            match a.as_str() {
                "armature" => s.armature = true,
                "viscous" => s.viscous = true,
                "coulomb" => s.coulomb = true,
                other => return Err(format!("unknown joint parameter `{other}` (known: armature, viscous, coulomb)")),
            }
        }
        Ok(s)
    }

    /// Checks what can be checked without the robot.
    ///
    /// # Errors
    /// A message naming the setting.
    pub fn validate(&self) -> Result<(), String> {
        self.parsed_modes()?;
        self.selection()?;
        if !(self.sign_velocity.is_finite() && self.sign_velocity > 0.0) {
            return Err(format!("`joint_adaptation.sign_velocity` {} must be positive", self.sign_velocity));
        }
        for (law, g) in &self.inv_gamma {
            if AdaptationLaw::from_name(law).is_none() {
                return Err(format!("joint gain given for unknown law `{law}`"));
            }
            if !(g.is_finite() && *g >= 0.0) {
                return Err(format!("joint 1/gamma of `{law}` is {g}; must be non-negative"));
            }
        }
        Ok(())
    }

    /// Adds every joint's parameters to `adaptation` (mode `Adapted`) with
    /// gain `1/gamma_J = joint_inv_gamma`.
    ///
    /// # Errors
    /// A message (for example a non-positive guess under the natural law,
    /// naming the joint).
    pub fn attach(&self, adaptation: Adaptation, estimate: &Model, joint_inv_gamma: f64) -> Result<Adaptation, String> {
        let joints: Vec<usize> = (0..estimate.nv()).collect();
        adaptation.with_joints(&joints, self.selection()?, estimate, Some(joint_inv_gamma)).map_err(|e| e.to_string())
    }
}
