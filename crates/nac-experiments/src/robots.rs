//! The built-in experiments on another robot (`cargo xtask sweep --robot`).
//!
//! The paper's experiments are written for the WAM: every joint follows
//! `A_k (cos(2 pi t / T) - 1)` from `q = 0`, the payloads sit on the WAM's
//! tool plate, and the friction experiments use the WAM's joint values. On
//! another robot, [`for_robot`] keeps everything else and changes only:
//!
//! - **the trajectory, fitted to the joint limits** ([`shape_for_limits`]):
//!   joint `i` with limits `[l_i, u_i]` (range `r_i = u_i - l_i`) follows
//!   `c_i + s_i A_k (cos(2 pi t / T) - 1)` with
//!   $$ s_i = \min\left(1, \frac{f\, r_i}{2 A_{max}}\right), \qquad c_i = \frac{l_i + u_i}{2} + s_i A_{max}, \qquad f = 0.8, $$
//!   `A_max` the experiment's largest round amplitude. So the swing
//!   `[c_i - 2 s_i A_k, c_i]` is centred in the limits and covers at most
//!   80 % of the range (10 % margin each side at `A_max`); `s_i = 1` (the
//!   paper's amplitude) wherever it fits. Unlimited joints (continuous)
//!   keep `s_i = 1`, `c_i = 0`.
//! - **the payload frame** of payload experiments: a frame chosen by name,
//!   by default the last moving link.
//! - **experiments with WAM joint values** (the friction experiments, whose
//!   armature and friction are the WAM's) are skipped with a message: there
//!   are no such values for another robot. A TOML file with the robot's own
//!   values runs them.

use crate::ExperimentError;
use crate::spec::{Cases, Experiment, TrajectoryJoints};
use nac_multibody::Model;

/// The largest fraction of a joint's range the trajectory sweeps.
pub const RANGE_FRACTION: f64 = 0.8;

/// A built-in experiment on another robot: run it, or skip it and say why.
#[derive(Clone, Debug, PartialEq)]
pub enum ForRobot {
    /// The experiment adapted to the robot.
    Run(Box<Experiment>),
    /// It cannot run on this robot as it is.
    Skip {
        /// Why.
        reason: String,
    },
}

/// The folder name of a robot's results: its file name without extension
/// (`assets/robots/panda.urdf` -> `panda`), restricted to letters, digits,
/// `-` and `_`.
pub fn robot_folder_name(path: &std::path::Path) -> String {
    let stem = path.file_stem().map_or_else(|| "robot".into(), |s| s.to_string_lossy().to_string());
    let name: String = stem.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' { c } else { '_' }).collect();
    if name.is_empty() { "robot".into() } else { name }
}

/// Per-joint scales and offsets that fit a trajectory of largest amplitude
/// `max_amplitude` into `model`'s joint limits (module docs); `None` when no
/// joint has finite limits (the paper's trajectory then stands).
pub fn shape_for_limits(model: &Model, max_amplitude: f64) -> Option<TrajectoryJoints> {
    let limited = |l: &nac_multibody::JointLimits| l.lower.is_finite() && l.upper.is_finite() && l.upper > l.lower;
    if !model.joints().iter().any(|j| limited(&j.limits)) {
        return None;
    }
    let (mut scale, mut offset) = (Vec::new(), Vec::new());
    for j in model.joints() {
        let l = &j.limits;
        if limited(l) && max_amplitude > 0.0 {
            let s = (RANGE_FRACTION * (l.upper - l.lower) / (2.0 * max_amplitude)).min(1.0);
            scale.push(s);
            offset.push(0.5 * (l.lower + l.upper) + s * max_amplitude);
        } else {
            scale.push(1.0);
            offset.push(0.0);
        }
    }
    Some(TrajectoryJoints { scale, offset })
}

/// Adapts the built-in experiment `exp` (written for the WAM) to `robot`,
/// loaded from `robot_path` (recorded in the experiment). `payload_frame`
/// names the frame payloads are placed in (default: the last moving link).
///
/// # Errors
/// [`ExperimentError::Invalid`] if the payload frame does not exist or is
/// fixed to the base (listing the frames there are), or if the adapted
/// experiment does not fit the robot.
pub fn for_robot(
    exp: &Experiment,
    robot: &Model,
    robot_path: &str,
    payload_frame: Option<&str>,
) -> Result<ForRobot, ExperimentError> {
    if exp.plant.joints.is_some() || exp.joint_adaptation.is_some() {
        return Ok(ForRobot::Skip {
            reason: format!(
                "`{}` uses the WAM's joint armature and friction (docs/wam7.md), and there are no such values for `{}`; to run it, save `cargo xtask show {}` as a TOML file with the robot's values and sweep that",
                exp.name,
                robot.name(),
                exp.name
            ),
        });
    }
    let mut e = exp.clone();
    e.robot = robot_path.to_string();
    let max_amplitude = e.trajectory.amplitudes.iter().fold(0.0, |m: f64, a| m.max(a.abs()));
    e.trajectory.joints = shape_for_limits(robot, max_amplitude);
    if let Cases::Payload { frame, .. } = &mut e.cases {
        let name = payload_frame.map_or_else(|| robot.body_name(robot.nv() - 1).to_string(), str::to_string);
        match robot.frame(&name) {
            Some(f) if f.body.is_some() => *frame = name,
            found => {
                let mut names: Vec<&str> = (0..robot.nv()).map(|i| robot.body_name(i)).collect();
                names.extend(robot.frames().iter().filter(|f| f.body.is_some()).map(|f| f.name.as_str()));
                return Err(ExperimentError::Invalid {
                    experiment: e.name.clone(),
                    message: format!(
                        "payload frame `{name}` {} on robot `{}`; frames on moving bodies: {}",
                        if found.is_some() { "is fixed to the base" } else { "does not exist" },
                        robot.name(),
                        names.join(", ")
                    ),
                });
            }
        }
    }
    e.validate()?;
    e.validate_for(robot)?;
    Ok(ForRobot::Run(Box::new(e)))
}
