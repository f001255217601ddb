//! Adaptive control of manipulators after Lee, Wensing and Park, "A Natural
//! Adaptive Control Law for Robot Manipulators" (ICRA 2018).
//!
//! - [`ControlLaw`]: Slotine-Li passivity-based control (eq. 7; Remark 1's
//!   gains `K = lambda M(q, Phi_hat)`, `Lambda = lambda 1`, or constant
//!   diagonal gains) and adaptive computed-torque control (eq. 2, 6).
//! - [`AdaptationLaw`]: No-adaptation, Euclidean, Const. pullback and the
//!   natural law (eq. 27) with three discrete steps, each with one gain
//!   `1/gamma`, for any subset of links ([`Adaptation`]).
//! - Composite adaptation ([`AdaptiveController::with_composite`],
//!   [`Composite`]): every law driven by `b + kappa W^T e`, with the
//!   prediction error `e` of the filtered regressor (no `qdd` needed).
//! - The indirect scheme ([`AdaptiveController::with_indirect`],
//!   [`Indirect`]): certainty equivalence on the geometric identification
//!   of `nac-identify` over an exponential window of filtered torque
//!   equations, re-solved every update period.
//! - [`AdaptiveController`]: one allocation-free control-and-adaptation tick.
//! - [`Plant`] and [`simulate`]: the true model under forward dynamics at the
//!   plant rate, the controller at the control rate with zero-order hold, the
//!   study's metrics ([`Metrics`]), and divergence detection.
//! - A realistic plant, every feature off by default: the true model's joint
//!   friction ([`PlantFriction`]), torque saturation
//!   ([`Plant::set_torque_limits`]), encoder quantisation and noise with a
//!   filtered finite-difference velocity ([`Sensing`]), and a control delay
//!   of whole ticks ([`SimConfig::delay_ticks`]).
//! - [`Reference`] trajectories, [`Payload`]s, and the indirect
//!   least-squares baseline [`fit_least_squares`].
//!
//! # Signs and scaling
//! `q_tilde = q - q_d`, `v = qd_d - Lambda q_tilde`, `a = qdd_d - Lambda qd_tilde`,
//! `r = qd - v`; every adaptation law is driven by `b` (eq. 23): `b = Y^T r`
//! for Slotine-Li (with `Y` evaluated at `a - lambda r` under Remark 1) and
//! `b = Y(q, qd, qdd)^T M_hat^-1 B^T P e` for computed torque. The natural
//! law uses the metric `tr(P^-1 X P^-1 Y)` without the paper's factor 1/2, so
//! that its vector form is exactly `dPhi/dt = -(1/gamma) G(Phi)^-1 b`.

mod adaptation;
mod batch;
mod composite;
mod controller;
mod error;
mod indirect;
mod least_squares;
mod lyapunov;
mod noise;
mod payload;
mod plant;
mod sensing;
mod simulate;
mod trajectory;

pub use adaptation::{Adaptation, AdaptationLaw, JointParamSelection};
pub use batch::{BatchPlant, ClosedLoop, FinishedLoop, LANE_WIDTHS, simulate_batch, simulate_lanes, simulate_stream};
pub use composite::{Composite, composite_law_from_name};
pub use controller::{AdaptiveController, ComputedTorqueGains, ControlLaw, SlotineLiGains};
pub use error::ControlError;
pub use indirect::{Indirect, IndirectPrior, IndirectSettings};
pub use least_squares::{LeastSquaresFit, fit_least_squares};
pub use lyapunov::solve_lyapunov;
pub use nac_spd::update::NaturalStep;
pub use noise::perturbed_estimate;
pub use payload::Payload;
pub use plant::{Integrator, Plant, PlantFriction};
pub use sensing::{Sensing, Sensor};
pub use simulate::{Metrics, Record, RoundMetrics, SimConfig, SimOutcome, Termination, simulate};
pub use trajectory::{Desired, Reference};
