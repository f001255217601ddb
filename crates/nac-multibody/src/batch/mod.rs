//! Dynamics of `K` trials of one mechanism in lockstep, one trial per SIMD
//! lane (structure of arrays), for Monte-Carlo studies that step many
//! copies of the same robot: the plant's forward dynamics and the
//! controllers' Slotine-Li torques.
//!
//! - [`BatchModel`]: the shared structure, with per-lane inertias and
//!   armatures (payloads and joint parameters may differ between trials).
//! - [`BatchData`]: the preallocated workspace.
//! - [`aba_batch`]: the articulated-body algorithm, lane `l` within
//!   rounding of [`crate::aba`] on lane `l`'s inputs.
//! - [`SlotineLiBatch`]: Slotine-Li inverse dynamics and the adaptation
//!   signal `b = Y^T r` with per-lane parameters, lane `l` within rounding
//!   of [`crate::slotine_li_with_adjoint`].
//! - [`SingleLaneAba`], [`SingleLaneSlotineLi`]: the kernels for one trial,
//!   on slices.
//! - [`dispatch`], [`native_width`]: the instruction set a batch width runs
//!   under, and the width that suits the machine.
//! - [`Lane`], [`V3`], [`M3`]: the lane types; [`sin_cos`], vector sines
//!   and cosines.
//!
//! # Same bits whatever the batch
//! Each lane performs the same floating-point operations whatever the batch
//! width and the other lanes hold; IEEE-754 arithmetic, the fused
//! multiply-add included, is correctly rounded per operation, so a lane's
//! result cannot depend on the batch width, on the instruction set the
//! kernel was dispatched to, or on the other lanes. Tests check this with
//! exact equality. (The simulated plant, `nac_control::Plant`, steps with
//! this kernel on one lane, so a trial gives the same numbers alone and in
//! a batch.)
//!
//! # Against the scalar ABA
//! The kernel is not the scalar [`crate::aba`] lane by lane: it reads a
//! revolute joint's column of the articulated inertia instead of
//! multiplying by `S`, stores the blocks `A` and `C` as symmetric matrices,
//! multiplies by one reciprocal `1/D` per joint instead of dividing by `D`,
//! fuses multiply-adds, computes sines and cosines as vectors
//! ([`sin_cos`], within one or two units in the last place of libm's),
//! splits the transform across a joint about `z` behind a quarter turn
//! about `x` into a plane rotation and a renaming of entries (`axial`),
//! and reads a leaf's articulated inertia from the model instead of
//! copying it. It agrees
//! with [`crate::aba`] to rounding: tested to 1e-12 relative on random
//! states of every bundled robot and of random trees; seen below 2e-15.
//!
//! # Example
//! ```
//! use nac_multibody::batch::{BatchData, BatchModel, Lane, aba_batch};
//! use nac_multibody::{Data, Model, aba};
//!
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/wam7.urdf");
//! let robot = Model::from_urdf_file(path)?;
//! let n = robot.nv();
//! let batch = BatchModel::<4>::new(&[robot.clone()])?;
//! let mut data = BatchData::new(&batch);
//! // Lane l at q = 0.1 l on every joint, at rest, no torque.
//! let q: Vec<Lane<4>> = (0..n).map(|_| Lane([0.0, 0.1, 0.2, 0.3])).collect();
//! let zero = vec![Lane::splat(0.0); n];
//! let (qdd, failed) = aba_batch(&batch, &mut data, &q, &zero, &zero)?;
//! assert!(failed.is_empty());
//! let mut scalar = Data::new(&robot);
//! let expected = aba(&robot, &mut scalar, &vec![0.2; n], &vec![0.0; n], &vec![0.0; n])?;
//! assert!((0..n).all(|i| (qdd[i].0[2] - expected[i]).abs() < 1e-12 * (1.0 + expected[i].abs())));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod aba;
mod axial;
pub mod lane;
mod model;
mod sincos;
mod single;
mod slotine;
mod spatial;

pub use aba::{BatchData, LaneMask, aba_batch};
pub use lane::{Lane, M3, V3};
pub use model::{BatchError, BatchModel};
pub use sincos::sin_cos;
pub use single::{SingleLaneAba, SingleLaneSlotineLi};
pub use slotine::SlotineLiBatch;

/// Runs `op` under the instruction set that suits a batch of `K` lanes:
/// AVX-512 (x86-64-v4) for `K >= 8` where the machine has it, otherwise
/// AVX2+FMA (x86-64-v3) where present, else the baseline. Narrow batches do
/// not use AVX-512: measured on the WAM, `K = 1` and `K = 2` were 1.4x and
/// 1.3x slower under it (docs/benchmarks.md). The instruction set never
/// changes a lane's result (see "Same bits whatever the batch"). Public so
/// that code stepping the same batches (the batched plant's integrator in
/// `nac-control`) is vectorised the same way; `op`'s body should be
/// `#[inline(always)]` for the instruction set to reach it.
#[inline(always)]
pub fn dispatch<const K: usize, Op: pulp::WithSimd>(op: Op) -> Op::Output {
    if K >= 8 { pulp::Arch::new().dispatch(op) } else { nac_spd::update::dispatch_four_wide(op) }
}

/// The batch width that suits this machine: 8 where AVX-512 (x86-64-v4) is
/// available, so that one lane vector is one 512-bit register, otherwise 4
/// (one AVX2 register). Any width gives the same numbers; this one gives
/// the most trials per second (docs/benchmarks.md).
pub fn native_width() -> usize {
    #[cfg(target_arch = "x86_64")]
    if pulp::x86::V4::try_new().is_some() {
        return 8;
    }
    4
}
