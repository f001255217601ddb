//! Rigid-body dynamics of manipulators: models from URDF or code, and the
//! algorithms an adaptive controller needs, in the style of Pinocchio.
//!
//! A [`Model`] is immutable structure plus the inertial parameters `Phi`
//! (10 per body, in the order of `nac-spatial`); a [`Data`] holds every
//! buffer. Algorithms take `(&Model, &mut Data, inputs)`, return a reference
//! into `Data`, and never allocate.
//!
//! | algorithm | function | cost |
//! |---|---|---|
//! | forward kinematics | [`forward_kinematics`], [`frame_pose`], [`frame_jacobian`] | O(n) |
//! | inverse dynamics (RNEA) | [`rnea`], [`nonlinear_effects`] | O(n) |
//! | generalised gravity `g(q)` (subtree weights) | [`gravity_torques`] | O(n) |
//! | Slotine-Li inverse dynamics `M a + C v + g` | [`slotine_li`] | O(n) |
//! | ... with the adaptation signal `b = Y^T r` | [`slotine_li_with_adjoint`] | O(n) |
//! | Slotine-Li regressor `Y(q, qd, a, v)` | [`slotine_li_regressor`], [`regressor`] | O(n^2) |
//! | mass matrix (CRBA) | [`crba`] | O(n^2) |
//! | Coriolis matrix (Christoffel-consistent) | [`coriolis_matrix`] | O(n^2) |
//! | forward dynamics (ABA) | [`aba`] | O(n) |
//! | forward dynamics (CRBA + Cholesky) | [`forward_dynamics_crba`] | O(n^3) |
//! | solve `M(q) x = y` | [`mass_matrix_solve`] | O(n^3) |
//! | energy | [`kinetic_energy`], [`potential_energy`] | O(n) |
//! | momentum regressors `Y_p Phi = M qd`, `Y_c Phi = -C^T qd + g` | [`MomentumRegressor`] | O(n^2) |
//! | filtered regressor `W Phi = tau_f` (no `qdd`) | [`FilteredRegressor`] | O(n^2) |
//!
//! # Example
//! ```
//! use nac_multibody::{Data, Model, slotine_li_regressor};
//!
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/wam7.urdf");
//! let model = Model::from_urdf_file(path)?;
//! let mut data = Data::new(&model);
//! let n = model.nv();
//! let (q, qd, a, v) = (vec![0.1; n], vec![0.2; n], vec![0.3; n], vec![0.4; n]);
//! let y = slotine_li_regressor(&model, &mut data, &q, &qd, &v, &a)?.clone();
//! let tau = nac_multibody::slotine_li(&model, &mut data, &q, &qd, &v, &a)?;
//! let y_phi = &y * nalgebra::DVector::from_vec(model.params());
//! assert!((y_phi - nalgebra::DVector::from_column_slice(tau)).norm() < 1e-9);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod algorithms;
pub mod batch;
mod data;
mod error;
mod joint;
mod model;
mod urdf;
mod urdf_writer;

pub use algorithms::aba::{aba, forward_dynamics_crba};
pub use algorithms::coriolis::coriolis_matrix;
pub use algorithms::crba::crba;
pub use algorithms::energy::{kinetic_energy, potential_energy};
pub use algorithms::filtered::FilteredRegressor;
pub use algorithms::friction::{SignFunction, TANH_SATURATION, friction_torques, joint_regressor, saturating_tanh};
pub use algorithms::gravity::gravity_torques;
pub use algorithms::kinematics::{ReferenceFrame, forward_kinematics, frame_jacobian, frame_pose};
pub use algorithms::mass_solve::mass_matrix_solve;
pub use algorithms::momentum::MomentumRegressor;
pub use algorithms::regressor::{regressor, slotine_li_regressor};
pub use algorithms::rnea::{nonlinear_effects, rnea};
pub use algorithms::slotine_li::{slotine_li, slotine_li_with_adjoint};
pub use data::Data;
pub use error::{DynamicsError, ModelError};
pub use joint::{Joint, JointKind, JointLimits, JointParams};
pub use model::generic_configuration;
pub use model::{Frame, Model, ModelBuilder, STANDARD_GRAVITY};
pub use urdf::{
    BodySummary, IGNORED_ELEMENTS, JointSummary, MimicSummary, NEAR_INCONSISTENT_MARGIN, UrdfOptions, UrdfReport,
    UrdfWarning,
};
