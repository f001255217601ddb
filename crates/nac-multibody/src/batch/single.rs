//! The batched kernel for one trial, on plain slices.

use super::aba::{BatchData, aba_batch};
use super::lane::Lane;
use super::model::{BatchError, BatchModel};
use super::slotine::SlotineLiBatch;
use crate::error::{check_len, check_lens};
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

/// [`SlotineLiBatch`] on one lane, taking and returning slices: the
/// Slotine-Li torque and adaptation signal a single controller computes
/// (`nac_control::AdaptiveController`), with the same bits as the
/// controller's lane in any batch. Allocates nothing after
/// [`SingleLaneSlotineLi::new`].
#[derive(Clone, Debug)]
pub struct SingleLaneSlotineLi {
    model: BatchModel<1>,
    work: SlotineLiBatch<1>,
    /// `q`, `qd`, `v`, `a`, `r` as lane vectors.
    lanes: [Vec<Lane<1>>; 5],
    tau: Vec<f64>,
}

impl SingleLaneSlotineLi {
    /// The kernel for `model`'s structure.
    ///
    /// # Errors
    /// Never in practice (as [`SingleLaneAba::new`]).
    pub fn new(model: &Model) -> Result<Self, BatchError> {
        let batch = BatchModel::new(std::slice::from_ref(model))?;
        let n = model.nv();
        Ok(Self {
            work: SlotineLiBatch::new(&batch),
            model: batch,
            lanes: std::array::from_fn(|_| vec![Lane([0.0]); n]),
            tau: vec![0.0; n],
        })
    }

    /// Whether `model` has the structure this kernel was built for (bit
    /// for bit), so that [`SingleLaneSlotineLi::compute`] may take its
    /// parameters.
    pub fn fits(&self, model: &Model) -> bool {
        self.model.fits(model)
    }

    /// `tau = M(q) a + C(q, qd) v + g(q)` and `b = Y^T r` (written into
    /// `b_out`, length `10 n`) with `params`' link parameters and armatures,
    /// which must have this kernel's structure ([`SingleLaneSlotineLi::fits`]).
    ///
    /// # Errors
    /// [`DynamicsError::Dimension`] for a wrong length, or if `params` has
    /// another number of bodies.
    #[allow(clippy::too_many_arguments)]
    pub fn compute(
        &mut self,
        params: &Model,
        q: &[f64],
        qd: &[f64],
        v: &[f64],
        a: &[f64],
        r: &[f64],
        b_out: &mut [f64],
    ) -> Result<&[f64], DynamicsError> {
        let n = self.tau.len();
        check_lens(n, &[("q", q), ("qd", qd), ("v", v), ("a", a), ("r", r)])?;
        check_len("b_out", b_out, 10 * n)?;
        if params.nv() != n {
            return Err(DynamicsError::Dimension { what: "model (bodies)", expected: n, got: params.nv() });
        }
        for (lane, x) in self.lanes.iter_mut().zip([q, qd, v, a, r]) {
            for (l, v) in lane.iter_mut().zip(x) {
                *l = Lane([*v]);
            }
        }
        self.work.set_lane(0, params);
        let [lq, lqd, lv, la, lr] = &self.lanes;
        self.work.compute(&self.model, lq, lqd, lv, la, lr)?;
        for (i, (t, bi)) in self.tau.iter_mut().zip(b_out.chunks_exact_mut(10)).enumerate() {
            *t = self.work.tau()[i].0[0];
            for (x, lane) in bi.iter_mut().zip(self.work.b(i)) {
                *x = lane.0[0];
            }
        }
        Ok(&self.tau)
    }
}
