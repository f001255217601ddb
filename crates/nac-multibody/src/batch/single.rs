//! The batched kernel for one trial, on plain slices.

use super::aba::{BatchData, aba_batch};
use super::lane::Lane;
use super::model::{BatchError, BatchModel};
use crate::error::check_lens;
use crate::{DynamicsError, Model};

/// [`aba_batch`] on one lane, taking and returning slices: the forward
/// dynamics a single simulated trial steps with (`nac_control::Plant`, the
/// Python bindings' `plant_aba`). A lane's numbers do not depend on the
/// batch width, so this gives the same bits as the trial's lane in any
/// batch. Allocates nothing after [`SingleLaneAba::new`].
#[derive(Clone, Debug)]
pub struct SingleLaneAba {
    model: BatchModel<1>,
    data: BatchData<1>,
    /// `q`, `qd`, `tau` as lane vectors.
    lanes: [Vec<Lane<1>>; 3],
    qdd: Vec<f64>,
}

impl SingleLaneAba {
    /// The kernel for `model`.
    ///
    /// # Errors
    /// Never in practice: a model always fits a batch with itself (the
    /// structure is compared bit for bit); the [`BatchError`] is passed on.
    pub fn new(model: &Model) -> Result<Self, BatchError> {
        let batch = BatchModel::new(std::slice::from_ref(model))?;
        let n = model.nv();
        let lanes = std::array::from_fn(|_| vec![Lane([0.0]); n]);
        Ok(Self { data: BatchData::new(&batch), model: batch, lanes, qdd: vec![0.0; n] })
    }

    /// Takes `model`'s current parameters (inertias, armatures): refilled in
    /// place when the structure is the same, rebuilt (allocating) when it
    /// changed, for example a new gravity.
    ///
    /// # Errors
    /// As [`SingleLaneAba::new`].
    pub fn set_model(&mut self, model: &Model) -> Result<(), BatchError> {
        if self.model.set_lane(0, model).is_err() {
            *self = Self::new(model)?;
        }
        Ok(())
    }

    /// The accelerations of the last [`SingleLaneAba::aba`] call.
    pub fn qdd(&self) -> &[f64] {
        &self.qdd
    }

    /// `qdd = FD(q, qd, tau)` for the model last given.
    ///
    /// # Errors
    /// As [`crate::aba`]: [`DynamicsError::Dimension`] for a wrong length,
    /// [`DynamicsError::SingularArticulatedInertia`] where a joint's
    /// articulated inertia is not positive.
    pub fn aba(&mut self, q: &[f64], qd: &[f64], tau: &[f64]) -> Result<&[f64], DynamicsError> {
        check_lens(self.qdd.len(), &[("q", q), ("qd", qd), ("tau", tau)])?;
        for (lane, x) in self.lanes.iter_mut().zip([q, qd, tau]) {
            for (l, v) in lane.iter_mut().zip(x) {
                *l = Lane([*v]);
            }
        }
        let [lq, lqd, ltau] = &self.lanes;
        let (qdd, failed) = aba_batch(&self.model, &mut self.data, lq, lqd, ltau)?;
        for (o, a) in self.qdd.iter_mut().zip(qdd) {
            *o = a.0[0];
        }
        match self.data.lane_error(0) {
            Some(e) if failed.contains(0) => Err(e),
            _ => Ok(&self.qdd),
        }
    }
}
