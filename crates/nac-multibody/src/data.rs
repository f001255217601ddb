//! The preallocated workspace of the dynamics algorithms.

use crate::Model;
use faer::dyn_stack::{MemBuffer, StackReq};
use nac_spatial::{ArticulatedInertia, CoriolisFactor, Force, Inertia, Motion, Se3, Vec3};
use nalgebra::{DMatrix, Matrix6xX};

/// All scratch buffers and outputs of the algorithms for one [`Model`]
/// (Pinocchio's `Data`). Built once with [`Data::new`]; the algorithms take
/// `(&Model, &mut Data, inputs)` and allocate nothing.
///
/// A `Data` fits every model with the same number of joints (for example a
/// clone of the model holding estimated parameters).
pub struct Data {
    pub(crate) n: usize,
    /// Pose of body i in its parent's frame.
    pub(crate) x_parent: Vec<Se3>,
    /// Pose of body i in the base frame.
    pub(crate) x_world: Vec<Se3>,
    /// Body velocities (body frame).
    pub(crate) v: Vec<Motion>,
    /// Slotine-Li reference velocities (body frame).
    pub(crate) w: Vec<Motion>,
    /// Accelerations (body frame; include minus gravity).
    pub(crate) a: Vec<Motion>,
    /// Slotine-Li "r" velocities for the adjoint pass.
    pub(crate) rho: Vec<Motion>,
    /// Forces transmitted by joints (body frame).
    pub(crate) f: Vec<Force>,
    pub(crate) tau: Vec<f64>,
    pub(crate) qdd: Vec<f64>,
    pub(crate) scratch: Vec<f64>,
    // Articulated-body algorithm.
    pub(crate) ia: Vec<ArticulatedInertia>,
    pub(crate) pa: Vec<Force>,
    pub(crate) u: Vec<Force>,
    pub(crate) d: Vec<f64>,
    pub(crate) uu: Vec<f64>,
    pub(crate) c: Vec<Motion>,
    // Composite inertias (CRBA, Coriolis).
    pub(crate) ic: Vec<Inertia>,
    pub(crate) bc: Vec<CoriolisFactor>,
    pub(crate) s_world: Vec<Motion>,
    pub(crate) sdot_world: Vec<Motion>,
    /// CRBA's four-wide workspace: poses (three rotation columns and the
    /// translation), joint screws (`[w; v]`) and composite inertias (three
    /// columns of `bar I` and `[h, m]`), each 3-vector padded with a zero.
    pub(crate) crba_pose: Vec<[[f64; 4]; 4]>,
    pub(crate) crba_screw: Vec<[[f64; 4]; 2]>,
    pub(crate) crba_composite: Vec<[[f64; 4]; 4]>,
    /// `sin` and `cos` of each revolute joint's signed angle `sign q_i`
    /// (the kinematics' first step, four joints per vector call).
    pub(crate) sin_q: Vec<f64>,
    pub(crate) cos_q: Vec<f64>,
    pub(crate) mass: DMatrix<f64>,
    // Subtree masses and first moments in base coordinates (gravity).
    pub(crate) sub_mass: Vec<f64>,
    pub(crate) sub_moment: Vec<Vec3>,
    pub(crate) coriolis: DMatrix<f64>,
    pub(crate) regressor: DMatrix<f64>,
    pub(crate) joint_regressor: DMatrix<f64>,
    pub(crate) jacobian: Matrix6xX<f64>,
    // Cholesky of the mass matrix (faer, in place).
    pub(crate) chol: DMatrix<f64>,
    pub(crate) chol_buf: MemBuffer,
}

impl std::fmt::Debug for Data {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Data")
            .field("nv", &self.n)
            .field("tau", &self.tau)
            .field("qdd", &self.qdd)
            .finish_non_exhaustive()
    }
}

/// A copy of every buffer (the last outputs included) with a scratch stack
/// of its own (faer's scratch holds nothing between calls).
impl Clone for Data {
    fn clone(&self) -> Self {
        Self {
            n: self.n,
            x_parent: self.x_parent.clone(),
            x_world: self.x_world.clone(),
            v: self.v.clone(),
            w: self.w.clone(),
            a: self.a.clone(),
            rho: self.rho.clone(),
            f: self.f.clone(),
            tau: self.tau.clone(),
            qdd: self.qdd.clone(),
            scratch: self.scratch.clone(),
            ia: self.ia.clone(),
            pa: self.pa.clone(),
            u: self.u.clone(),
            d: self.d.clone(),
            uu: self.uu.clone(),
            c: self.c.clone(),
            ic: self.ic.clone(),
            bc: self.bc.clone(),
            s_world: self.s_world.clone(),
            sdot_world: self.sdot_world.clone(),
            crba_pose: self.crba_pose.clone(),
            crba_screw: self.crba_screw.clone(),
            crba_composite: self.crba_composite.clone(),
            sin_q: self.sin_q.clone(),
            cos_q: self.cos_q.clone(),
            mass: self.mass.clone(),
            sub_mass: self.sub_mass.clone(),
            sub_moment: self.sub_moment.clone(),
            coriolis: self.coriolis.clone(),
            regressor: self.regressor.clone(),
            joint_regressor: self.joint_regressor.clone(),
            jacobian: self.jacobian.clone(),
            chol: self.chol.clone(),
            chol_buf: MemBuffer::new(cholesky_scratch(self.n)),
        }
    }
}

/// The scratch faer's in-place Cholesky of an `n x n` matrix needs.
fn cholesky_scratch(n: usize) -> StackReq {
    faer::linalg::cholesky::llt::factor::cholesky_in_place_scratch::<f64>(n, faer::Par::Seq, Default::default())
}

impl Data {
    /// The workspace for `model`. Allocates everything the algorithms need.
    pub fn new(model: &Model) -> Self {
        let n = model.nv();
        let req = cholesky_scratch(n);
        Self {
            n,
            x_parent: vec![Se3::identity(); n],
            x_world: vec![Se3::identity(); n],
            v: vec![Motion::zero(); n],
            w: vec![Motion::zero(); n],
            a: vec![Motion::zero(); n],
            rho: vec![Motion::zero(); n],
            f: vec![Force::zero(); n],
            tau: vec![0.0; n],
            qdd: vec![0.0; n],
            scratch: vec![0.0; n],
            ia: vec![ArticulatedInertia::zero(); n],
            pa: vec![Force::zero(); n],
            u: vec![Force::zero(); n],
            d: vec![0.0; n],
            uu: vec![0.0; n],
            c: vec![Motion::zero(); n],
            ic: vec![Inertia::zero(); n],
            bc: vec![CoriolisFactor::zero(); n],
            s_world: vec![Motion::zero(); n],
            sdot_world: vec![Motion::zero(); n],
            crba_pose: vec![[[0.0; 4]; 4]; n],
            crba_screw: vec![[[0.0; 4]; 2]; n],
            crba_composite: vec![[[0.0; 4]; 4]; n],
            sin_q: vec![0.0; n],
            cos_q: vec![1.0; n],
            mass: DMatrix::zeros(n, n),
            sub_mass: vec![0.0; n],
            sub_moment: vec![Vec3::zeros(); n],
            coriolis: DMatrix::zeros(n, n),
            regressor: DMatrix::zeros(n, 10 * n),
            joint_regressor: DMatrix::zeros(n, 3 * n),
            jacobian: Matrix6xX::zeros(n),
            chol: DMatrix::zeros(n, n),
            chol_buf: MemBuffer::new(req),
        }
    }

    /// Number of joints this workspace is sized for.
    pub fn nv(&self) -> usize {
        self.n
    }

    /// The joint torques of the last inverse-dynamics call.
    pub fn tau(&self) -> &[f64] {
        &self.tau
    }

    /// The joint accelerations of the last forward-dynamics call.
    pub fn qdd(&self) -> &[f64] {
        &self.qdd
    }

    /// The mass matrix of the last [`crate::crba`] call (full, symmetric).
    pub fn mass_matrix(&self) -> &DMatrix<f64> {
        &self.mass
    }

    /// The Coriolis matrix of the last [`crate::coriolis_matrix`] call.
    pub fn coriolis_matrix(&self) -> &DMatrix<f64> {
        &self.coriolis
    }

    /// The `n x 10n` regressor of the last regressor call.
    pub fn regressor(&self) -> &DMatrix<f64> {
        &self.regressor
    }

    /// The `n x 3n` joint-parameter regressor of the last
    /// [`crate::joint_regressor`] call.
    pub fn joint_regressor(&self) -> &DMatrix<f64> {
        &self.joint_regressor
    }

    /// The `6 x n` Jacobian of the last [`crate::frame_jacobian`] call.
    pub fn jacobian(&self) -> &Matrix6xX<f64> {
        &self.jacobian
    }

    /// The pose of body `i` in the base frame, after any algorithm that
    /// runs the kinematics (all of them).
    pub fn body_pose(&self, i: usize) -> &Se3 {
        &self.x_world[i]
    }

    /// The spatial velocity of body `i` in its own frame, after an algorithm
    /// that takes velocities.
    pub fn body_velocity(&self, i: usize) -> &Motion {
        &self.v[i]
    }
}
