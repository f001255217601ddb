//! The structure shared by the trials of a batch, and each lane's parameters.

use super::axial::AxialJoint;
use super::lane::{Lane, M3, V3};
use super::spatial::{BArticulated, BInertia, BMotion};
use crate::{JointKind, Model};
use nac_spatial::Vec3;

/// Why models cannot be batched together.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BatchError {
    /// No model was given.
    #[error("a batch needs at least one model")]
    Empty,
    /// More models than lanes.
    #[error("{got} models do not fit a batch of {lanes} lanes")]
    TooManyLanes {
        /// Models given.
        got: usize,
        /// Lanes of the batch.
        lanes: usize,
    },
    /// A lane index out of range.
    #[error("lane {lane} does not exist in a batch of {lanes} lanes")]
    NoSuchLane {
        /// The lane asked for.
        lane: usize,
        /// Lanes of the batch.
        lanes: usize,
    },
    /// A model's structure differs from the batch's: lanes may differ only
    /// in their inertial and joint parameters.
    #[error("model `{model}` cannot share a batch with `{first}`: {what} differs")]
    StructureMismatch {
        /// The batch's (first) model.
        first: String,
        /// The model that does not fit.
        model: String,
        /// What differs (for example `the parent of body 3`).
        what: String,
    },
}

/// The mechanism of `K` trials stepped in lockstep: one tree of joints
/// (kinds, axes, placements, gravity) shared by every lane, and per lane
/// the bodies' inertias and the joints' armatures, so each trial can carry
/// its own payload and joint parameters.
///
/// Built from up to `K` [`Model`]s of the same structure
/// ([`BatchModel::new`]); lanes beyond them repeat the first model.
#[derive(Clone, Debug)]
pub struct BatchModel<const K: usize> {
    pub(crate) structure: Model,
    pub(crate) subspaces: Vec<BMotion<K>>,
    pub(crate) inertias: Vec<BInertia<K>>,
    /// `ArticulatedInertia::from(inertia)`, the start of ABA's inward pass.
    pub(crate) rigid_ia: Vec<BArticulated<K>>,
    pub(crate) armature: Vec<Lane<K>>,
    /// `placement.rot` and `placement.trans` of every joint, in every lane.
    pub(crate) placement_rot: Vec<M3<K>>,
    pub(crate) placement_trans: Vec<V3<K>>,
    /// For prismatic joints, `placement.rot * axis`.
    pub(crate) prismatic_dir: Vec<V3<K>>,
    /// For a revolute joint about a coordinate axis of its frame, that axis
    /// and its sign (`S = sign e_axis`), so that the articulated-body
    /// algorithm reads `I^A S` off a column instead of multiplying.
    pub(crate) revolute_axis: Vec<Option<(usize, f64)>>,
    /// For a revolute joint about `+-z` behind a placement turned about `x`
    /// by a multiple of `pi/2`, the split transform of [`super::axial`].
    pub(crate) axial: Vec<Option<AxialJoint<K>>>,
    /// Whether body `i` has no child.
    pub(crate) leaf: Vec<bool>,
    /// Whether body `i` is the last child of its parent in index order, the
    /// first the inward pass meets.
    pub(crate) first_child: Vec<bool>,
}

impl<const K: usize> BatchModel<K> {
    /// The batch of `models` (1 to `K` of them, all of one structure); the
    /// lanes past `models.len()` hold copies of `models[0]`.
    ///
    /// # Errors
    /// [`BatchError::Empty`], [`BatchError::TooManyLanes`], or
    /// [`BatchError::StructureMismatch`] naming what differs.
    pub fn new(models: &[Model]) -> Result<Self, BatchError> {
        let first = models.first().ok_or(BatchError::Empty)?;
        if models.len() > K {
            return Err(BatchError::TooManyLanes { got: models.len(), lanes: K });
        }
        let n = first.nv();
        let mut out = Self {
            structure: first.clone(),
            subspaces: (0..n).map(|i| BMotion::splat(first.motion_subspace(i))).collect(),
            inertias: vec![BInertia::default(); n],
            rigid_ia: vec![BArticulated::default(); n],
            armature: vec![Lane::splat(0.0); n],
            placement_rot: first.joints().iter().map(|j| M3::splat(&j.placement.rot)).collect(),
            placement_trans: first.joints().iter().map(|j| V3::splat(&j.placement.trans)).collect(),
            prismatic_dir: first
                .joints()
                .iter()
                .map(|j| match j.kind {
                    JointKind::Prismatic => V3::splat(&(j.placement.rot * j.axis())),
                    JointKind::Revolute => V3::splat(&Vec3::zeros()),
                })
                .collect(),
            revolute_axis: first
                .joints()
                .iter()
                .map(|j| match (j.kind, j.alignment()) {
                    (JointKind::Revolute, (Some(axis), sign)) => Some((axis, sign)),
                    _ => None,
                })
                .collect(),
            axial: first.joints().iter().map(AxialJoint::new).collect(),
            leaf: (0..n).map(|i| (0..n).all(|j| first.parent(j) != Some(i))).collect(),
            first_child: (0..n)
                .map(|i| first.parent(i).is_some_and(|p| (i + 1..n).all(|j| first.parent(j) != Some(p))))
                .collect(),
        };
        for l in 0..K {
            out.set_lane(l, models.get(l).unwrap_or(first))?;
        }
        Ok(out)
    }

    /// Number of joints.
    pub fn nv(&self) -> usize {
        self.structure.nv()
    }

    /// The model whose structure the batch shares (lane 0's model as given to
    /// [`BatchModel::new`]).
    pub fn structure(&self) -> &Model {
        &self.structure
    }

    /// Whether `model` has the batch's structure (bit for bit; see
    /// [`BatchModel::set_lane`]).
    pub fn fits(&self, model: &Model) -> bool {
        structure_difference(&self.structure, model).is_none()
    }

    /// Replaces lane `lane`'s parameters by `model`'s (inertias and
    /// armatures), so one batch can be refilled trial after trial without
    /// allocating.
    ///
    /// # Errors
    /// [`BatchError::NoSuchLane`], or [`BatchError::StructureMismatch`] if
    /// `model` has another structure (then the lane is unchanged).
    pub fn set_lane(&mut self, lane: usize, model: &Model) -> Result<(), BatchError> {
        if lane >= K {
            return Err(BatchError::NoSuchLane { lane, lanes: K });
        }
        if let Some(what) = structure_difference(&self.structure, model) {
            return Err(BatchError::StructureMismatch {
                first: self.structure.name().to_string(),
                model: model.name().to_string(),
                what,
            });
        }
        for i in 0..model.nv() {
            self.inertias[i].set_lane(lane, model.inertia(i));
            self.rigid_ia[i].set_lane_rigid(lane, model.inertia(i));
            self.armature[i].0[lane] = model.armature(i);
        }
        Ok(())
    }
}

/// What differs between the structures of `a` and `b`, if anything: the
/// number of joints, a parent, a joint's kind, axis or placement, gravity.
/// Names, limits, frames and parameters may differ. Numbers are compared
/// bit for bit, so that a model always fits a batch with itself, NaN
/// gravity included.
fn structure_difference(a: &Model, b: &Model) -> Option<String> {
    if a.nv() != b.nv() {
        return Some(format!("the number of joints ({} against {})", a.nv(), b.nv()));
    }
    if !same_bits(a.gravity().as_slice(), b.gravity().as_slice()) {
        return Some("gravity".to_string());
    }
    for i in 0..a.nv() {
        let (ja, jb) = (a.joint(i), b.joint(i));
        if a.parent(i) != b.parent(i) {
            return Some(format!("the parent of body {i}"));
        }
        let (pa, pb) = (&ja.placement, &jb.placement);
        let same_numbers = same_bits(ja.axis().as_slice(), jb.axis().as_slice())
            && same_bits(pa.rot.as_slice(), pb.rot.as_slice())
            && same_bits(pa.trans.as_slice(), pb.trans.as_slice());
        if ja.kind != jb.kind || !same_numbers {
            return Some(format!("joint {i} (`{}`: kind, axis or placement)", ja.name));
        }
    }
    None
}

/// Whether `a` and `b` hold the same doubles, bit for bit.
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}
