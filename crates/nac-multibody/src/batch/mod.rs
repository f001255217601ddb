//! Forward dynamics of `K` trials of one mechanism in lockstep, one trial
//! per SIMD lane (structure of arrays), for Monte-Carlo studies that step
//! many copies of the same robot.
//!
//! - [`BatchModel`]: the shared structure, with per-lane inertias and
//!   armatures (payloads and joint parameters may differ between trials).
//! - [`BatchData`]: the preallocated workspace.
//! - [`aba_batch`]: the articulated-body algorithm, lane `l` bit-identical
//!   to [`crate::aba`] on lane `l`'s inputs.
//! - [`Lane`], [`V3`], [`M3`]: the lane types.
//!
//! # Why bit-identical
//! Each lane performs exactly the floating-point operations of the scalar
//! code, in the same order (nalgebra's order for its small fixed-size
//! products, reproduced in [`lane`]); IEEE-754 arithmetic is correctly
//! rounded per operation and Rust never fuses `a * b + c`, so a lane's
//! result cannot depend on the batch width, the instruction set the kernel
//! was dispatched to, or the other lanes. Tests check this with exact
//! equality.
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
//! assert!((0..n).all(|i| qdd[i].0[2] == expected[i]));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod aba;
pub mod lane;
mod model;
mod spatial;

pub use aba::{BatchData, LaneMask, aba_batch};
pub use lane::{Lane, M3, V3};
pub use model::{BatchError, BatchModel};
