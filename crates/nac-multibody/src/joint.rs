//! One-degree-of-freedom joints: revolute and prismatic about an axis.

use nac_spatial::{Mat3, Motion, Se3, Vec3, rot_axis_angle};

/// The kind of a one-degree-of-freedom joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// Rotation about the axis (URDF `revolute` and `continuous`).
    Revolute,
    /// Translation along the axis (URDF `prismatic`).
    Prismatic,
}

/// Position, velocity and effort limits of a joint. Unlimited entries are
/// infinite. The dynamics never enforce them; they are data for users.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    /// Lowest position (rad or m).
    pub lower: f64,
    /// Highest position (rad or m).
    pub upper: f64,
    /// Largest speed (rad/s or m/s).
    pub velocity: f64,
    /// Largest effort (N m or N).
    pub effort: f64,
}

impl JointLimits {
    /// No limits at all.
    pub const NONE: JointLimits =
        JointLimits { lower: f64::NEG_INFINITY, upper: f64::INFINITY, velocity: f64::INFINITY, effort: f64::INFINITY };
}

/// The joint-level parameters of one joint, beyond the rigid bodies:
/// `psi_j = [Ia_j, Fv_j, Fc_j]` (in this order wherever they appear in a
/// parameter vector, after the `10 n` link parameters).
///
/// - `armature` `Ia` (kg m^2 or kg): the rotor inertia reflected through the
///   transmission, `Ia = J_rotor N^2`. It adds `Ia qdd_j` to the joint torque,
///   `diag(Ia)` to the mass matrix, and is part of every rigid-body algorithm
///   (as in Pinocchio 3 and later).
/// - `viscous` `Fv` (N m s/rad or N s/m) and `coulomb` `Fc` (N m or N): the
///   friction torque `tau_f = Fv qd + Fc s(qd)`, with `s` a sign function
///   ([`crate::SignFunction`]). Friction is *not* part of RNEA, CRBA or ABA:
///   it is a separate term that plants and controllers add
///   ([`crate::friction_torques`]).
///
/// All three are non-negative; a model refuses negative or non-finite values
/// ([`crate::Model::set_joint_params`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointParams {
    /// Reflected rotor inertia `Ia >= 0`.
    pub armature: f64,
    /// Viscous friction coefficient `Fv >= 0`.
    pub viscous: f64,
    /// Coulomb friction level `Fc >= 0`.
    pub coulomb: f64,
}

impl JointParams {
    /// No armature, no friction (the rigid-body model of the paper).
    pub const ZERO: JointParams = JointParams { armature: 0.0, viscous: 0.0, coulomb: 0.0 };

    /// Names of the three parameters, in vector order.
    pub const NAMES: [&'static str; 3] = ["armature", "viscous", "coulomb"];

    /// `[Ia, Fv, Fc]`.
    #[inline]
    pub fn to_array(&self) -> [f64; 3] {
        [self.armature, self.viscous, self.coulomb]
    }

    /// From `[Ia, Fv, Fc]` (not checked; see [`JointParams::first_invalid`]).
    #[inline]
    pub fn from_array(psi: [f64; 3]) -> Self {
        Self { armature: psi[0], viscous: psi[1], coulomb: psi[2] }
    }

    /// The first parameter that is negative or not finite, with its name.
    pub fn first_invalid(&self) -> Option<(&'static str, f64)> {
        Self::NAMES.into_iter().zip(self.to_array()).find(|(_, x)| !(x.is_finite() && *x >= 0.0))
    }
}

/// Which coordinate axis a joint axis is, if any: lets the joint transform
/// skip the general Rodrigues formula.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Alignment {
    X,
    Y,
    Z,
    General,
}

/// A joint: its kind, unit axis (in the child frame, which coincides with
/// the joint frame), its placement in the parent body's frame, and limits.
///
/// The pose of the child frame in the parent frame at position `q` is
/// `placement * J(q)`, with `J(q)` the rotation by `q` about the axis
/// (revolute) or the translation by `q` along it (prismatic).
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// The joint's name.
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    axis: Vec3,
    /// Pose of the joint frame in the parent body's frame at `q = 0`.
    pub placement: Se3,
    /// Limits (not enforced).
    pub limits: JointLimits,
    alignment: Alignment,
    sign: f64,
}

impl Joint {
    /// A joint about (or along) `axis`, which is normalised here.
    ///
    /// # Panics
    /// Never; a zero or non-finite axis is rejected by the model builder
    /// before a `Joint` is made (see [`crate::ModelBuilder::add_body`]), and
    /// this constructor then returns `None`.
    pub fn new(
        name: impl Into<String>,
        kind: JointKind,
        axis: Vec3,
        placement: Se3,
        limits: JointLimits,
    ) -> Option<Self> {
        let norm = axis.norm();
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        let axis = axis / norm;
        let (alignment, sign) = if axis.y == 0.0 && axis.z == 0.0 {
            (Alignment::X, axis.x.signum())
        } else if axis.x == 0.0 && axis.z == 0.0 {
            (Alignment::Y, axis.y.signum())
        } else if axis.x == 0.0 && axis.y == 0.0 {
            (Alignment::Z, axis.z.signum())
        } else {
            (Alignment::General, 1.0)
        };
        Some(Self { name: name.into(), kind, axis, placement, limits, alignment, sign })
    }

    /// The unit axis, in the child (joint) frame.
    #[inline]
    pub fn axis(&self) -> &Vec3 {
        &self.axis
    }

    /// The coordinate axis (0, 1, 2) the joint axis lies along, if any, and
    /// the axis's sign: what [`Joint::transform`] specialises on (and the
    /// batched kernel, which also reads such a joint's column of the
    /// articulated inertia).
    #[inline]
    pub(crate) fn alignment(&self) -> (Option<usize>, f64) {
        let k = match self.alignment {
            Alignment::X => Some(0),
            Alignment::Y => Some(1),
            Alignment::Z => Some(2),
            Alignment::General => None,
        };
        (k, self.sign)
    }

    /// The motion subspace `S` in the child frame: `[axis; 0]` for a
    /// revolute joint, `[0; axis]` for a prismatic one.
    #[inline]
    pub fn motion_subspace(&self) -> Motion {
        match self.kind {
            JointKind::Revolute => Motion::new(self.axis, Vec3::zeros()),
            JointKind::Prismatic => Motion::new(Vec3::zeros(), self.axis),
        }
    }

    /// The joint's axis in the coordinates of a frame in which the joint's
    /// child frame has pose `x`: `R a` (for an axis-aligned joint, a column
    /// of `R` times the sign of the axis).
    #[inline]
    pub(crate) fn direction_in(&self, x: &Se3) -> Vec3 {
        match self.alignment {
            Alignment::General => x.rot * self.axis,
            aligned => {
                let k = match aligned {
                    Alignment::X => 0,
                    Alignment::Y => 1,
                    _ => 2,
                };
                x.rot.column(k) * self.axis[k]
            }
        }
    }

    /// The motion subspace carried to another frame, `x.act_motion(S)`, for
    /// `x` the pose of the joint frame in that frame. For a revolute joint
    /// about a coordinate axis `R axis` is a signed column of `R`, so this
    /// skips the products with zeros (same values as the general product).
    #[inline]
    pub(crate) fn screw_in(&self, x: &Se3) -> Motion {
        match (self.kind, self.alignment) {
            (JointKind::Revolute, Alignment::General) => {
                let ang = x.rot * self.axis;
                Motion::new(ang, x.trans.cross(&ang))
            }
            (JointKind::Revolute, aligned) => {
                let k = match aligned {
                    Alignment::X => 0,
                    Alignment::Y => 1,
                    _ => 2,
                };
                let ang = x.rot.column(k) * self.axis[k];
                Motion::new(ang, x.trans.cross(&ang))
            }
            (JointKind::Prismatic, _) => Motion::new(Vec3::zeros(), x.rot * self.axis),
        }
    }

    /// The pose of the child frame in the parent body's frame at position `q`.
    #[inline]
    pub fn transform(&self, q: f64) -> Se3 {
        let (s, c) = match (self.kind, self.alignment) {
            (JointKind::Revolute, Alignment::X | Alignment::Y | Alignment::Z) => (q * self.sign).sin_cos(),
            _ => (0.0, 1.0),
        };
        self.transform_with(q, s, c)
    }

    /// [`Joint::transform`] given `(s, c) = (sin, cos)(sigma q)` for a
    /// revolute joint about a coordinate axis (ignored otherwise: a general
    /// axis computes its own, a prismatic joint needs none).
    #[inline]
    pub(crate) fn transform_with(&self, q: f64, s: f64, c: f64) -> Se3 {
        let p = &self.placement;
        match self.kind {
            JointKind::Revolute => {
                let r = &p.rot;
                let rot = match self.alignment {
                    // R_p * R_axis(q), touching only the two affected columns.
                    Alignment::Z => {
                        let (c0, c1) = (r.column(0), r.column(1));
                        Mat3::from_columns(&[c0 * c + c1 * s, c1 * c - c0 * s, r.column(2).into_owned()])
                    }
                    Alignment::X => {
                        let (c1, c2) = (r.column(1), r.column(2));
                        Mat3::from_columns(&[r.column(0).into_owned(), c1 * c + c2 * s, c2 * c - c1 * s])
                    }
                    Alignment::Y => {
                        let (c0, c2) = (r.column(0), r.column(2));
                        Mat3::from_columns(&[c0 * c - c2 * s, r.column(1).into_owned(), c2 * c + c0 * s])
                    }
                    Alignment::General => r * rot_axis_angle(&self.axis, q),
                };
                Se3::new(rot, p.trans)
            }
            JointKind::Prismatic => Se3::new(p.rot, p.trans + p.rot * self.axis * q),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nac_spatial::{exp_so3, rot_axis_angle};
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(101), ..ProptestConfig::default() })]

        #[test]
        fn aligned_fast_paths_match_rodrigues(w in proptest::array::uniform3(-2.0..2.0f64), t in proptest::array::uniform3(-1.0..1.0f64), q in -4.0..4.0f64, k in 0usize..6) {
            let placement = Se3::new(exp_so3(&Vec3::from(w)), Vec3::from(t));
            let mut axis = Vec3::zeros();
            axis[k % 3] = if k < 3 { 1.0 } else { -2.0 };
            let j = Joint::new("j", JointKind::Revolute, axis, placement, JointLimits::NONE).unwrap();
            let expected = placement * Se3::from_rotation(rot_axis_angle(&axis.normalize(), q));
            prop_assert!((j.transform(q).to_homogeneous() - expected.to_homogeneous()).norm() < 1e-12);
        }
    }

    #[test]
    fn screw_in_is_act_motion() {
        let x = Se3::new(exp_so3(&Vec3::new(0.3, -1.1, 2.0)), Vec3::new(0.2, -0.5, 0.9));
        let axes = [Vec3::x(), Vec3::y(), Vec3::z(), -Vec3::x(), Vec3::new(0.0, -3.0, 0.0), Vec3::new(0.1, 0.2, -0.7)];
        for kind in [JointKind::Revolute, JointKind::Prismatic] {
            for axis in axes {
                let j = Joint::new("j", kind, axis, Se3::identity(), JointLimits::NONE).unwrap();
                let expected = x.act_motion(&j.motion_subspace());
                assert!((j.screw_in(&x) - expected).coord_norm() < 1e-15, "{kind:?} {axis:?}");
            }
        }
    }

    #[test]
    fn prismatic_translates_along_axis() {
        let j = Joint::new("p", JointKind::Prismatic, Vec3::new(0.0, 3.0, 4.0), Se3::identity(), JointLimits::NONE)
            .unwrap();
        assert!((j.transform(2.0).trans - Vec3::new(0.0, 1.2, 1.6)).norm() < 1e-15);
        assert_eq!(j.motion_subspace().ang, Vec3::zeros());
    }

    #[test]
    fn zero_axis_is_refused() {
        assert!(Joint::new("j", JointKind::Revolute, Vec3::zeros(), Se3::identity(), JointLimits::NONE).is_none());
        assert!(
            Joint::new("j", JointKind::Revolute, Vec3::new(f64::NAN, 0.0, 1.0), Se3::identity(), JointLimits::NONE)
                .is_none()
        );
    }
}
