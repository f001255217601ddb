//! Spatial algebra for rigid-body dynamics, in Featherstone's notation.
//!
//! This crate is the lowest layer of `nac`. It knows rigid transforms, 6D
//! spatial vectors and rigid-body inertia, and nothing about robots, files or
//! controllers. Everything is `f64`, fixed-size (nalgebra `SMatrix`), and no
//! function allocates on the heap.
//!
//! # Conventions
//! - A spatial **motion** vector is `[omega; v]`, angular part first
//!   (Featherstone, *Rigid Body Dynamics Algorithms* (RBDA), sec. 2.2);
//!   `v` is the velocity of the body-fixed point at the frame origin.
//! - A spatial **force** vector is `[n; f]`, moment about the frame origin
//!   first.
//! - An [`Se3`] `x = (R, t)` is the pose of a frame B in a frame A: it maps
//!   B-coordinates of a point to A-coordinates, `p_A = R p_B + t`. Acting with
//!   it on a spatial vector ([`Se3::act_motion`], [`Se3::act_force`]) changes
//!   its coordinates from B to A; that is Featherstone's `^A X_B`. The inverse
//!   action is `^B X_A`.
//! - Inertial parameters of one body are the 10-vector
//!   `phi = [m, h_x, h_y, h_z, I_xx, I_yy, I_zz, I_xy, I_yz, I_zx]`
//!   (Lee, Wensing and Park, ICRA 2018, sec. II): mass, first moment `h = m c`
//!   and the rotational inertia **about the frame origin**, with tensor
//!   entries (`I_xy = -integral(x y dm)`).
//!
//! # Example
//! ```
//! use nac_spatial::{Inertia, Motion, Se3, Vec3};
//! use approx::assert_relative_eq;
//!
//! // A 2 kg body with its centre of mass 0.1 m along x of its frame.
//! let body = Inertia::from_mass_com_inertia(2.0, Vec3::new(0.1, 0.0, 0.0), nalgebra::Matrix3::identity() * 0.01);
//! // Its frame sits 0.5 m up the parent's z axis, turned 90 degrees about z.
//! let x = Se3::from_xyz_rpy(Vec3::new(0.0, 0.0, 0.5), Vec3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2));
//! let v_body = Motion::new(Vec3::new(0.0, 0.0, 1.0), Vec3::zeros());
//! // Momentum is frame-independent: transform the body, or transform the result.
//! let h_parent = x.act_force(&(body * v_body));
//! let h_parent2 = body.transformed(&x) * x.act_motion(&v_body);
//! assert_relative_eq!(h_parent.to_vector(), h_parent2.to_vector(), epsilon = 1e-14);
//! ```

mod articulated;
mod coriolis;
mod inertia;
mod regressor;
mod se3;
mod so3;
mod vectors;

pub use articulated::ArticulatedInertia;
pub use coriolis::CoriolisFactor;
pub use inertia::Inertia;
pub use regressor::{
    BodyRegressor, bilinear_gradient, body_regressor, body_regressor_columns, body_regressor_transpose_apply,
    inertia_regressor,
};
pub use se3::Se3;
pub use so3::{
    exp_so3, left_jacobian_so3, log_so3, rot_axis_angle, rot_x, rot_y, rot_z, rotation_from_rpy, rpy_from_rotation,
    skew, unskew,
};
pub use vectors::{Force, Motion};

/// A 3-vector of `f64`.
pub type Vec3 = nalgebra::Vector3<f64>;
/// A 3x3 matrix of `f64`.
pub type Mat3 = nalgebra::Matrix3<f64>;
/// A 4x4 matrix of `f64` (homogeneous transforms, pseudo-inertias).
pub type Mat4 = nalgebra::Matrix4<f64>;
/// A 6-vector of `f64` (a spatial vector in coordinates).
pub type Vec6 = nalgebra::Vector6<f64>;
/// A 6x6 matrix of `f64` (a spatial operator in coordinates).
pub type Mat6 = nalgebra::Matrix6<f64>;
/// A 10-vector of `f64`: the inertial parameters `phi` of one body.
pub type Vec10 = nalgebra::SVector<f64, 10>;
/// A 6x10 matrix of `f64`: a body regressor, spatial force per unit `phi`.
pub type Mat6x10 = nalgebra::SMatrix<f64, 6, 10>;
