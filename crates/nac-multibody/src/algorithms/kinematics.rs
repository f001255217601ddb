//! Forward kinematics and frame Jacobians.

use super::update_placements;
use crate::error::{DynamicsError, check_data, check_len};
use crate::{Data, Frame, Model};
use nac_spatial::Se3;
use nalgebra::Matrix6xX;

/// Which coordinates a Jacobian is expressed in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReferenceFrame {
    /// Base (world) coordinates, velocity of the body-fixed point at the base
    /// origin (Featherstone's spatial velocity in ground coordinates).
    World,
    /// The frame's own coordinates (body twist).
    Local,
}

/// Computes every body's pose for joint positions `q`; read them with
/// [`Data::body_pose`] or [`frame_pose`]. O(n).
///
/// # Errors
/// [`DynamicsError::Dimension`] if `q` has the wrong length.
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[f64]) -> Result<(), DynamicsError> {
    check_data(data, model.nv())?;
    check_len("q", q, model.nv())?;
    update_placements(model, data, q);
    Ok(())
}

/// The pose in the base frame of a fixed frame, after
/// [`forward_kinematics`] (or any algorithm) has run for the wanted `q`.
pub fn frame_pose(data: &Data, frame: &Frame) -> Se3 {
    match frame.body {
        Some(b) => data.x_world[b] * frame.placement,
        None => frame.placement,
    }
}

/// The 6 x n Jacobian of `frame` at `q`: column `j` is the spatial velocity
/// of the frame per unit `qd_j` (zero for joints that do not support it).
/// With [`ReferenceFrame::World`] the columns are the joint screws in base
/// coordinates; with [`ReferenceFrame::Local`], in the frame's coordinates.
/// O(n) after the O(n) kinematics.
///
/// # Errors
/// [`DynamicsError::Dimension`] if `q` has the wrong length.
pub fn frame_jacobian<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    frame: &Frame,
    reference: ReferenceFrame,
) -> Result<&'d Matrix6xX<f64>, DynamicsError> {
    forward_kinematics(model, data, q)?;
    data.jacobian.fill(0.0);
    let pose = frame_pose(data, frame);
    let mut k = frame.body;
    while let Some(j) = k {
        let s = data.x_world[j].act_motion(model.motion_subspace(j));
        let s = match reference {
            ReferenceFrame::World => s,
            ReferenceFrame::Local => pose.inv_act_motion(&s),
        };
        data.jacobian.set_column(j, &s.to_vector());
        k = model.parent(j);
    }
    Ok(&data.jacobian)
}
