//! The geometry of rigid-body inertial parameters (Lee, Wensing and Park,
//! ICRA 2018, sections III and IV).
//!
//! One body's inertial parameters
//! `phi = [m, h_x, h_y, h_z, I_xx, I_yy, I_zz, I_xy, I_yz, I_zx]` map linearly
//! and one-to-one to a symmetric 4x4 *pseudo-inertia* (paper eq. 10-12)
//!
//! $$ P = f(\phi) = \begin{bmatrix} \tfrac12\mathrm{tr}(I)\mathbf 1 - I & h \\ h^T & m \end{bmatrix}
//!    = \int \begin{bmatrix} r \\ 1\end{bmatrix}\begin{bmatrix} r \\ 1\end{bmatrix}^T \rho(r)\,dV, $$
//!
//! and `phi` is physically consistent (realisable by a non-negative mass
//! density) exactly when `P` is positive-definite. This crate provides:
//!
//! - [`pseudo_inertia`] (`f`), [`inertial_params`] (`f^-1`), the adjoint
//!   [`adjoint`] (`f^*`), and change of frame `T P T^T`
//!   ([`transform_pseudo_inertia`], [`transform_params`]);
//! - uniform solid [`Shape`]s as parameters;
//! - physical consistency with a quantitative margin ([`consistency`],
//!   [`triangle_inequalities`]);
//! - the log-det Bregman divergence (eq. 18-20), the affine-invariant metric
//!   (eq. 13) and geodesic distance (eq. 14), the pullback metric `G(phi)`,
//!   and the natural gradient `b -> f^-1(P f^*(b) P)`;
//! - discrete steps of the natural adaptation law (eq. 27) in [`update`];
//! - the same geometry on positive scalars (joint armature and friction,
//!   1x1 positive-definite matrices) in [`scalar`];
//! - the log-Cholesky chart of Rucker and Wensing (2022) in [`log_cholesky`].
//!
//! # Scaling of the metric
//! The paper's eq. 13 writes `<X, Y>_P = 1/2 tr(P^-1 X P^-1 Y)`. This crate
//! uses `g_P(X, Y) = tr(P^-1 X P^-1 Y)`, without the 1/2, everywhere
//! ([`metric_inner`], [`pullback_metric`]). With this scaling the geodesic
//! distance is exactly eq. 14, `(sum log^2 lambda_i)^(1/2)`, and the vector
//! form of the natural law (eq. 28) is exactly
//! `dphi/dt = -(1/gamma) G(phi)^-1 b` with `G` the pullback of `g`, because
//! `G(phi)^-1 b = f^-1(P f^*(b) P)`. Remark 2 then reads
//! `D(P || P + dP) = 1/2 g_P(dP, dP) + O(|dP|^3)`.

mod columns;
mod divergence;
mod error;
mod fmap;
pub mod log_cholesky;
mod metric;
pub mod scalar;
mod shapes;
mod spd4;
pub mod update;

mod consistency_check;

pub use consistency_check::{Consistency, TriangleInequalities, consistency, is_consistent, triangle_inequalities};
pub use divergence::{bregman_divergence, bregman_divergence_params};
pub use error::SpdError;
pub use fmap::{adjoint, adjoint_inv, inertial_params, pseudo_inertia, transform_params, transform_pseudo_inertia};
pub use metric::{
    exp_map, geodesic_distance, geodesic_distance_params, geodesic_point, log_map, metric_inner, natural_gradient,
    natural_gradient_params, pullback_metric,
};
pub use shapes::Shape;
pub use spd4::{Cholesky4, expm4, symmetric_eigen4};

pub use nac_spatial::{Mat4, Vec10};

/// A 10x10 matrix of `f64`: the pullback metric of one body.
pub type Mat10 = nalgebra::SMatrix<f64, 10, 10>;
