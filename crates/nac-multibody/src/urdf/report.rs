//! What the loader made of a URDF file: the joints it kept, the bodies and
//! their masses, how close each body is to physical inconsistency, and the
//! warnings a user should see (`cargo xtask inspect`).

use std::collections::BTreeMap;
use std::fmt;

/// Bodies whose principal moments about the centre of mass `J1 <= J2 <= J3`
/// have a triangle margin `(J1 + J2 - J3) / (J1 + J2 + J3)` below this are
/// reported as nearly inconsistent: a relative perturbation of their
/// parameters of about this size (such as the study's noise on the initial
/// estimate) can leave the consistent set. Unlike the pseudo-inertia's
/// relative eigenvalue, this margin does not depend on units or size.
pub const NEAR_INCONSISTENT_MARGIN: f64 = 0.01;

/// A mimic relation found in the file (`<mimic joint multiplier offset>`).
#[derive(Clone, Debug, PartialEq)]
pub struct MimicSummary {
    /// The joint this one mimics.
    pub joint: String,
    /// `q = multiplier * q_joint + offset` (URDF default 1).
    pub multiplier: f64,
    /// (URDF default 0).
    pub offset: f64,
}

/// One moving joint as loaded.
#[derive(Clone, Debug, PartialEq)]
pub struct JointSummary {
    /// Its name.
    pub name: String,
    /// `revolute`, `continuous` or `prismatic`.
    pub kind: &'static str,
    /// The body (or base) it hangs from.
    pub parent: String,
    /// The link it moves.
    pub child: String,
    /// Lower and upper position limits (infinite for continuous joints).
    pub limits: (f64, f64),
    /// Set if the file declares it a mimic joint; it is loaded as an
    /// independent joint all the same.
    pub mimic: Option<MimicSummary>,
}

/// One moving body as loaded (its own link plus every link merged into it
/// through fixed joints).
#[derive(Clone, Debug, PartialEq)]
pub struct BodySummary {
    /// The link that moves with the joint.
    pub name: String,
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the body frame (m); zero for a massless body.
    pub com: [f64; 3],
    /// The pseudo-inertia's smallest eigenvalue relative to its largest:
    /// positive if physically consistent; `None` for a massless body.
    pub margin: Option<f64>,
    /// The triangle margin of the principal moments about the centre of
    /// mass, `(J1 + J2 - J3) / (J1 + J2 + J3)` (see
    /// [`NEAR_INCONSISTENT_MARGIN`]); `None` for a body without positive mass.
    pub triangle_margin: Option<f64>,
    /// Links merged into this body through fixed joints.
    pub merged: Vec<String>,
}

impl BodySummary {
    /// Distance of the centre of mass from the joint frame's origin (m).
    pub fn com_offset(&self) -> f64 {
        self.com.iter().map(|x| x * x).sum::<f64>().sqrt()
    }
}

/// Something the user should know about a loaded file.
#[derive(Clone, Debug, PartialEq)]
pub enum UrdfWarning {
    /// A moving body with no inertia at all (a "virtual" link of a
    /// multi-axis joint); fine as long as bodies further out carry mass.
    MasslessBody {
        /// The link.
        link: String,
    },
    /// A body whose triangle margin is below [`NEAR_INCONSISTENT_MARGIN`],
    /// or that is inconsistent (loaded only because consistency checks were
    /// off).
    NearlyInconsistent {
        /// The link.
        link: String,
        /// Its triangle margin (negative or NaN if inconsistent).
        margin: f64,
    },
    /// A link attached by a fixed joint, merged into a moving body (or the
    /// base) and kept as a frame.
    MergedFixedLink {
        /// The merged link.
        link: String,
        /// The body (or base) it was merged into.
        into: String,
    },
    /// A mimic joint, loaded as an independent joint.
    MimicJoint {
        /// The joint.
        joint: String,
        /// The joint it mimics.
        mimics: String,
    },
}

impl fmt::Display for UrdfWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            UrdfWarning::MasslessBody { link } => {
                write!(f, "link `{link}` moves but has no inertia (a massless intermediate link)")
            }
            UrdfWarning::NearlyInconsistent { link, margin } if margin.is_nan() || *margin <= 0.0 => {
                write!(f, "link `{link}` is physically inconsistent (triangle margin {margin:.3e})")
            }
            UrdfWarning::NearlyInconsistent { link, margin } => write!(
                f,
                "link `{link}` is nearly inconsistent (triangle margin {margin:.4} < {NEAR_INCONSISTENT_MARGIN}): relative parameter errors of that size can leave the consistent set"
            ),
            UrdfWarning::MergedFixedLink { link, into } => {
                write!(f, "link `{link}` is fixed: merged into `{into}` and kept as a frame")
            }
            UrdfWarning::MimicJoint { joint, mimics } => {
                write!(f, "joint `{joint}` mimics `{mimics}`: loaded as an independent joint")
            }
        }
    }
}

/// What the loader made of a URDF file.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfReport {
    /// The robot's name.
    pub robot: String,
    /// The file (or `<string>`).
    pub origin: String,
    /// The root link (the fixed base).
    pub base: String,
    /// The moving joints, in body order.
    pub joints: Vec<JointSummary>,
    /// The moving bodies, in body order.
    pub bodies: Vec<BodySummary>,
    /// Mass of the base and the links merged into it (kg); it never moves.
    pub base_mass: f64,
    /// Elements cut before parsing because they carry no dynamics, by name.
    pub ignored: BTreeMap<String, usize>,
    /// Warnings, in file order.
    pub warnings: Vec<UrdfWarning>,
}

impl UrdfReport {
    /// Total mass of the moving bodies (kg).
    pub fn moving_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }
}

impl fmt::Display for UrdfReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "robot `{}` from {}: {} moving joints, base `{}`",
            self.robot,
            self.origin,
            self.joints.len(),
            self.base
        )?;
        writeln!(f)?;
        writeln!(
            f,
            "{:>3}  {:<24} {:<10} {:<22} {:>9} {:>9}  mimic",
            "#", "joint", "type", "parent", "lower", "upper"
        )?;
        for (i, j) in self.joints.iter().enumerate() {
            let mimic =
                j.mimic.as_ref().map_or(String::new(), |m| format!("{} x {} + {}", m.joint, m.multiplier, m.offset));
            writeln!(
                f,
                "{i:>3}  {:<24} {:<10} {:<22} {:>9.4} {:>9.4}  {mimic}",
                j.name, j.kind, j.parent, j.limits.0, j.limits.1
            )?;
        }
        writeln!(f)?;
        writeln!(
            f,
            "{:>3}  {:<24} {:>10} {:>10} {:>11} {:>9}  merged links",
            "#", "body", "mass (kg)", "|com| (m)", "eig margin", "triangle"
        )?;
        for (i, b) in self.bodies.iter().enumerate() {
            let margin = b.margin.map_or("massless".to_string(), |m| format!("{m:.3e}"));
            let triangle = b.triangle_margin.map_or("-".to_string(), |m| format!("{m:.4}"));
            writeln!(
                f,
                "{i:>3}  {:<24} {:>10.4} {:>10.4} {:>11} {:>9}  {}",
                b.name,
                b.mass,
                b.com_offset(),
                margin,
                triangle,
                b.merged.join(", ")
            )?;
        }
        writeln!(f)?;
        writeln!(f, "total moving mass {:.4} kg (base {:.4} kg)", self.moving_mass(), self.base_mass)?;
        writeln!(f, "eig margin: smallest eigenvalue of the pseudo-inertia relative to its largest (> 0: consistent)")?;
        writeln!(f, "triangle: (J1 + J2 - J3) / (J1 + J2 + J3) of the principal moments about the centre of mass")?;
        if !self.ignored.is_empty() {
            let list: Vec<String> = self.ignored.iter().map(|(k, v)| format!("{v} <{k}>")).collect();
            writeln!(f, "ignored (no effect on dynamics): {}", list.join(", "))?;
        }
        if self.warnings.is_empty() {
            writeln!(f, "no warnings")?;
        } else {
            writeln!(f, "{} warnings:", self.warnings.len())?;
            for w in &self.warnings {
                writeln!(f, "  - {w}")?;
            }
        }
        Ok(())
    }
}
