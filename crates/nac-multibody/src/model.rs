//! The immutable description of a mechanism: its tree of bodies, joints,
//! fixed frames, gravity and inertial parameters.

use crate::error::ModelError;
use crate::joint::{Joint, JointKind, JointLimits, JointParams};
use nac_spatial::{Inertia, Motion, Se3, Vec3, Vec10};
use nac_spd::{consistency, transform_params, triangle_inequalities};

/// Standard gravity, along `-z` of the base frame (m/s^2).
pub const STANDARD_GRAVITY: f64 = 9.81;

/// A frame rigidly attached to a body (or to the base): a tool plate, a
/// sensor, a link merged through a fixed joint.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Its name (for URDF-merged links, the link's name).
    pub name: String,
    /// The body it is fixed to, or `None` for the base.
    pub body: Option<usize>,
    /// Its pose in that body's frame.
    pub placement: Se3,
}

/// A mechanism with `n` one-degree-of-freedom joints, one per moving body,
/// in a tree rooted at a fixed base.
///
/// Bodies are numbered `0..n` in topological order (a parent before its
/// children); body `i` moves with joint `i`, and its inertial parameters
/// `phi_i` are expressed in its own (joint) frame. The whole parameter vector
/// is `Phi = [phi_0; ...; phi_(n-1)]` of length `10 n`, body 0 nearest the base.
///
/// The structure is fixed once built. Only the parameters (and gravity) can
/// change, so a controller can keep an estimate in a clone and update it
/// every tick without rebuilding anything ([`Model::set_params`]).
#[derive(Clone, Debug)]
pub struct Model {
    name: String,
    base_name: String,
    joints: Vec<Joint>,
    body_names: Vec<String>,
    parents: Vec<Option<usize>>,
    /// The strict ancestors of every body, nearest first, flattened: those of
    /// body `i` are `ancestors[ancestor_start[i]..ancestor_start[i + 1]]`.
    /// Walking a slice instead of the parent links keeps the O(n^2) loops of
    /// CRBA, the Coriolis matrix and the regressor free of a chain of
    /// dependent loads.
    ancestors: Vec<usize>,
    ancestor_start: Vec<usize>,
    motion_subspaces: Vec<Motion>,
    params: Vec<Vec10>,
    inertias: Vec<Inertia>,
    joint_params: Vec<JointParams>,
    frames: Vec<Frame>,
    gravity: Vec3,
}

impl Model {
    /// The model's name (the URDF robot name).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The name of the fixed base (the URDF root link).
    pub fn base_name(&self) -> &str {
        &self.base_name
    }

    /// Number of joints `n` (= moving bodies = length of `q`).
    #[inline]
    pub fn nv(&self) -> usize {
        self.joints.len()
    }

    /// Number of inertial parameters, `10 n`.
    #[inline]
    pub fn n_params(&self) -> usize {
        10 * self.joints.len()
    }

    /// The joint of body `i`.
    #[inline]
    pub fn joint(&self, i: usize) -> &Joint {
        &self.joints[i]
    }

    /// All joints, in body order.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// The name of body `i` (its URDF link).
    pub fn body_name(&self, i: usize) -> &str {
        &self.body_names[i]
    }

    /// The index of the body with this name.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.body_names.iter().position(|n| n == name)
    }

    /// The parent body of body `i`, `None` if it hangs from the base.
    #[inline]
    pub fn parent(&self, i: usize) -> Option<usize> {
        self.parents[i]
    }

    /// All parents, in body order.
    #[inline]
    pub fn parents(&self) -> &[Option<usize>] {
        &self.parents
    }

    /// The strict ancestors of body `i` (the bodies whose joints support it,
    /// other than its own), nearest first: `parent(i)`, its parent, ...
    #[inline]
    pub(crate) fn ancestors(&self, i: usize) -> &[usize] {
        &self.ancestors[self.ancestor_start[i]..self.ancestor_start[i + 1]]
    }

    /// Whether `j` is `i` or one of its ancestors (`j` supports `i`).
    pub fn supports(&self, j: usize, i: usize) -> bool {
        let mut k = Some(i);
        while let Some(b) = k {
            if b == j {
                return true;
            }
            if b < j {
                return false;
            }
            k = self.parents[b];
        }
        false
    }

    /// The motion subspace `S_i` of joint `i`, in body `i`'s frame.
    #[inline]
    pub fn motion_subspace(&self, i: usize) -> &Motion {
        &self.motion_subspaces[i]
    }

    /// Gravity, as an acceleration vector in the base frame (m/s^2).
    #[inline]
    pub fn gravity(&self) -> &Vec3 {
        &self.gravity
    }

    /// Sets gravity (for example zero, for free-floating energy checks).
    pub fn set_gravity(&mut self, g: Vec3) {
        self.gravity = g;
    }

    /// The fixed frames (tool plates, merged links).
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }

    /// A frame by name; a body's own frame is also found by its name (with
    /// identity placement).
    pub fn frame(&self, name: &str) -> Option<Frame> {
        if let Some(f) = self.frames.iter().find(|f| f.name == name) {
            return Some(f.clone());
        }
        if name == self.base_name {
            return Some(Frame { name: name.to_string(), body: None, placement: Se3::identity() });
        }
        self.body_index(name).map(|i| Frame { name: name.to_string(), body: Some(i), placement: Se3::identity() })
    }

    /// The inertial parameters `phi_i` of body `i`.
    #[inline]
    pub fn link_params(&self, i: usize) -> &Vec10 {
        &self.params[i]
    }

    /// The spatial inertia of body `i` (from `phi_i`).
    #[inline]
    pub fn inertia(&self, i: usize) -> &Inertia {
        &self.inertias[i]
    }

    /// The whole parameter vector `Phi` (length `10 n`).
    pub fn params(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.n_params()];
        self.params_into(&mut out);
        out
    }

    /// Writes `Phi` into `out` (length `10 n`), without allocating.
    ///
    /// # Panics
    /// If `out` has the wrong length.
    pub fn params_into(&self, out: &mut [f64]) {
        assert_eq!(out.len(), self.n_params(), "params_into: output must have length 10 n");
        for (chunk, p) in out.chunks_exact_mut(10).zip(&self.params) {
            chunk.copy_from_slice(p.as_slice());
        }
    }

    /// Sets `phi_i` (no consistency check: estimates may leave the
    /// consistent set, and the dynamics are linear in `phi` anyway).
    #[inline]
    pub fn set_link_params(&mut self, i: usize, phi: &Vec10) {
        self.params[i] = *phi;
        self.inertias[i] = Inertia::from_phi(phi);
    }

    /// Sets the whole `Phi` from a slice of length `10 n`. Allocates nothing.
    ///
    /// # Errors
    /// [`crate::DynamicsError::Dimension`] if the length is wrong.
    pub fn set_params(&mut self, phi: &[f64]) -> Result<(), crate::DynamicsError> {
        crate::error::check_len("Phi", phi, self.n_params())?;
        for i in 0..self.nv() {
            let p = Vec10::from_column_slice(&phi[10 * i..10 * i + 10]);
            self.set_link_params(i, &p);
        }
        Ok(())
    }

    /// The joint-level parameters (armature, viscous and Coulomb friction)
    /// of joint `j`.
    #[inline]
    pub fn joint_params(&self, j: usize) -> &JointParams {
        &self.joint_params[j]
    }

    /// The armature (reflected rotor inertia) `Ia_j` of joint `j`.
    #[inline]
    pub fn armature(&self, j: usize) -> f64 {
        self.joint_params[j].armature
    }

    /// Whether any joint has a non-zero armature.
    pub fn has_armature(&self) -> bool {
        self.joint_params.iter().any(|p| p.armature != 0.0)
    }

    /// Whether any joint has non-zero friction.
    pub fn has_friction(&self) -> bool {
        self.joint_params.iter().any(|p| p.viscous != 0.0 || p.coulomb != 0.0)
    }

    /// Sets the joint-level parameters of joint `j`.
    ///
    /// # Errors
    /// [`ModelError::InvalidJointParameter`] (naming the joint) if a value is
    /// negative or not finite; [`ModelError::Lookup`] if `j` is out of range.
    pub fn set_joint_params(&mut self, j: usize, params: JointParams) -> Result<(), ModelError> {
        let Some(joint) = self.joints.get(j) else {
            return Err(ModelError::Lookup { what: format!("joint index {j} (the model has {})", self.nv()) });
        };
        if let Some((parameter, value)) = params.first_invalid() {
            return Err(ModelError::InvalidJointParameter {
                origin: self.name.clone(),
                joint: joint.name.clone(),
                parameter,
                value,
            });
        }
        self.joint_params[j] = params;
        Ok(())
    }

    /// Sets the joint-level parameters of joint `j` without checking them:
    /// for parameter *estimates*, which an adaptation law may drive negative
    /// (as it may drive link estimates out of the consistent set). The
    /// algorithms stay well defined; a negative armature can make the mass
    /// matrix indefinite, which forward dynamics reports.
    ///
    /// # Panics
    /// If `j` is out of range.
    #[inline]
    pub fn set_joint_params_unchecked(&mut self, j: usize, params: JointParams) {
        self.joint_params[j] = params;
    }

    /// The index of the joint with this name.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// All joint-level parameters `Psi = [psi_0; ...; psi_(n-1)]`,
    /// `psi_j = [Ia_j, Fv_j, Fc_j]`, length `3 n`.
    pub fn joint_param_vector(&self) -> Vec<f64> {
        self.joint_params.iter().flat_map(|p| p.to_array()).collect()
    }

    /// Adds the parameters `phi_frame` of a rigid body, given in frame
    /// `frame`'s coordinates, to the body that frame is fixed to (for a
    /// payload: `T P T^T` into the body frame, then summed). Returns the
    /// body index.
    ///
    /// # Errors
    /// [`ModelError::Lookup`] if the frame is unknown or fixed to the base.
    pub fn attach(&mut self, frame: &str, phi_frame: &Vec10) -> Result<usize, ModelError> {
        let f = self.frame(frame).ok_or_else(|| ModelError::Lookup { what: format!("no frame named `{frame}`") })?;
        let body = f
            .body
            .ok_or_else(|| ModelError::Lookup { what: format!("frame `{frame}` is fixed to the base, not a body") })?;
        let added = transform_params(&f.placement, phi_frame);
        let new = self.params[body] + added;
        self.set_link_params(body, &new);
        Ok(body)
    }
}

/// Builds a [`Model`] in code, body by body (the URDF loader uses it too).
#[derive(Clone, Debug)]
pub struct ModelBuilder {
    origin: String,
    model: Model,
}

impl ModelBuilder {
    /// An empty model with gravity `9.81 m/s^2` along `-z`.
    pub fn new(name: impl Into<String>) -> Self {
        Self {
            origin: "<builder>".to_string(),
            model: Model {
                name: name.into(),
                base_name: "base".to_string(),
                joints: Vec::new(),
                body_names: Vec::new(),
                parents: Vec::new(),
                ancestors: Vec::new(),
                ancestor_start: vec![0],
                motion_subspaces: Vec::new(),
                params: Vec::new(),
                inertias: Vec::new(),
                joint_params: Vec::new(),
                frames: Vec::new(),
                gravity: Vec3::new(0.0, 0.0, -STANDARD_GRAVITY),
            },
        }
    }

    /// Names the source in error messages (the URDF loader passes the file).
    pub fn origin(mut self, origin: impl Into<String>) -> Self {
        self.origin = origin.into();
        self
    }

    /// Names the fixed base.
    pub fn base_name(mut self, name: impl Into<String>) -> Self {
        self.model.base_name = name.into();
        self
    }

    /// Sets gravity (an acceleration in the base frame).
    pub fn gravity(mut self, g: Vec3) -> Self {
        self.model.gravity = g;
        self
    }

    /// Adds a body moved by a joint, and returns its index.
    ///
    /// `parent` is an existing body or `None` for the base; `placement` is
    /// the joint frame in the parent's frame at `q = 0`; `axis` is in the
    /// joint frame; `phi` are the body's parameters in the joint frame.
    ///
    /// # Errors
    /// [`ModelError::Lookup`] for an unknown parent, [`ModelError::BadAxis`]
    /// for a zero or non-finite axis, [`ModelError::DuplicateName`].
    pub fn add_body(
        &mut self,
        name: impl Into<String>,
        parent: Option<usize>,
        joint_name: impl Into<String>,
        kind: JointKind,
        axis: Vec3,
        placement: Se3,
        limits: JointLimits,
        phi: Vec10,
    ) -> Result<usize, ModelError> {
        let name = name.into();
        let joint_name = joint_name.into();
        if let Some(p) = parent
            && p >= self.model.nv()
        {
            return Err(ModelError::Lookup { what: format!("body `{name}`: parent index {p} does not exist yet") });
        }
        if self.name_taken(&name) {
            return Err(ModelError::DuplicateName { origin: self.origin.clone(), kind: "link", name });
        }
        if self.model.joints.iter().any(|j| j.name == joint_name) {
            return Err(ModelError::DuplicateName { origin: self.origin.clone(), kind: "joint", name: joint_name });
        }
        let joint =
            Joint::new(joint_name.clone(), kind, axis, placement, limits).ok_or_else(|| ModelError::BadAxis {
                origin: self.origin.clone(),
                joint: joint_name.clone(),
                axis: [axis.x, axis.y, axis.z],
            })?;
        if !placement.to_homogeneous().iter().all(|x| x.is_finite()) {
            return Err(ModelError::NonFinite { origin: self.origin.clone(), what: "placement", name: joint_name });
        }
        let m = &mut self.model;
        m.motion_subspaces.push(joint.motion_subspace());
        m.joints.push(joint);
        m.body_names.push(name);
        m.parents.push(parent);
        if let Some(p) = parent {
            m.ancestors.push(p);
            for k in m.ancestor_start[p]..m.ancestor_start[p + 1] {
                let a = m.ancestors[k];
                m.ancestors.push(a);
            }
        }
        m.ancestor_start.push(m.ancestors.len());
        m.params.push(phi);
        m.inertias.push(Inertia::from_phi(&phi));
        m.joint_params.push(JointParams::ZERO);
        Ok(m.nv() - 1)
    }

    /// Sets the joint-level parameters (armature, friction) of the joint of
    /// body `index`.
    ///
    /// # Errors
    /// [`ModelError::InvalidJointParameter`] naming the joint (and the
    /// builder's origin, e.g. the URDF file) for a negative or non-finite
    /// value; [`ModelError::Lookup`] for an unknown index.
    pub fn set_joint_params(&mut self, index: usize, params: JointParams) -> Result<(), ModelError> {
        let origin = self.origin.clone();
        self.model.set_joint_params(index, params).map_err(|e| match e {
            ModelError::InvalidJointParameter { joint, parameter, value, .. } => {
                ModelError::InvalidJointParameter { origin, joint, parameter, value }
            }
            other => other,
        })
    }

    /// Adds a frame fixed to `body` (or to the base) at `placement`.
    ///
    /// # Errors
    /// [`ModelError::Lookup`] for an unknown body, [`ModelError::DuplicateName`].
    pub fn add_frame(
        &mut self,
        name: impl Into<String>,
        body: Option<usize>,
        placement: Se3,
    ) -> Result<(), ModelError> {
        let name = name.into();
        if let Some(b) = body
            && b >= self.model.nv()
        {
            return Err(ModelError::Lookup { what: format!("frame `{name}`: body index {b} does not exist") });
        }
        if self.name_taken(&name) {
            return Err(ModelError::DuplicateName { origin: self.origin.clone(), kind: "link", name });
        }
        self.model.frames.push(Frame { name, body, placement });
        Ok(())
    }

    fn name_taken(&self, name: &str) -> bool {
        self.model.body_names.iter().any(|n| n == name) || self.model.frames.iter().any(|f| f.name == name)
    }

    /// Adds parameters (in the body frame) to an existing body, for links
    /// merged through fixed joints.
    pub(crate) fn add_params(&mut self, body: usize, phi: &Vec10) {
        let new = self.model.params[body] + phi;
        self.model.params[body] = new;
        self.model.inertias[body] = Inertia::from_phi(&new);
    }

    /// Finishes the model. With `check_consistency`, every body that carries
    /// inertia must be physically consistent (`f(phi)` positive-definite);
    /// a body with no inertia at all (a massless "virtual" link of a
    /// multi-axis joint) is allowed. In any case every value must be finite
    /// and every joint must move some inertia: the articulated inertia
    /// `D_i = S_i^T I^A_i S_i + Ia_i` (RBDA sec. 7.3) of each joint, at a
    /// generic configuration ([`generic_configuration`]), must be positive.
    /// `D_i = 0` means the whole subtree outboard of joint `i` carries no
    /// inertia the joint can move (a massless leaf, or a point mass on the
    /// joint's axis), so `M(q)` is singular and forward dynamics undefined.
    ///
    /// # Errors
    /// [`ModelError::Empty`], [`ModelError::NonFinite`],
    /// [`ModelError::InconsistentInertia`], [`ModelError::SingularJoint`]
    /// (naming the joint).
    pub fn build(self, check_consistency: bool) -> Result<Model, ModelError> {
        let m = self.model;
        if m.nv() == 0 {
            return Err(ModelError::Empty { origin: self.origin });
        }
        for i in 0..m.nv() {
            let phi = &m.params[i];
            let name = &m.body_names[i];
            if !phi.iter().all(|x| x.is_finite()) {
                return Err(ModelError::NonFinite {
                    origin: self.origin,
                    what: "inertial parameters",
                    name: name.clone(),
                });
            }
            let massless = phi.iter().all(|x| *x == 0.0);
            if check_consistency
                && !massless
                && let Some(condition) = inconsistency(phi)
            {
                return Err(ModelError::InconsistentInertia { origin: self.origin, link: name.clone(), condition });
            }
        }
        if let Some((i, value)) = singular_joint(&m) {
            return Err(ModelError::SingularJoint {
                origin: self.origin,
                joint: m.joints[i].name.clone(),
                link: m.body_names[i].clone(),
                value,
            });
        }
        Ok(m)
    }
}

/// A configuration with no special structure, inside the joint limits:
/// `q_i = 0.5 + 0.1 i` (rad or m), clamped to `[lower, upper]`. Zero
/// articulated inertia at such a configuration is structural, not an
/// accident of alignment (a point mass can sit on an axis at `q = 0`).
pub fn generic_configuration(model: &Model) -> Vec<f64> {
    model
        .joints()
        .iter()
        .enumerate()
        .map(|(i, j)| {
            let q = 0.5 + 0.1 * i as f64;
            if j.limits.lower <= j.limits.upper { q.clamp(j.limits.lower, j.limits.upper) } else { q }
        })
        .collect()
}

/// The outermost joint whose articulated inertia is zero (relative to the
/// largest one, `|D_i| <= 1e-12 max_j |D_j|`), with its value.
fn singular_joint(model: &Model) -> Option<(usize, f64)> {
    let mut data = crate::Data::new(model);
    let q = generic_configuration(model);
    let d = crate::algorithms::aba::joint_articulated_inertias(model, &mut data, &q);
    let scale = d.iter().map(|x| x.abs()).fold(0.0, f64::max);
    (0..model.nv()).rev().find(|&i| d[i].abs() <= 1e-12 * scale || d[i] == 0.0).map(|i| (i, d[i]))
}

/// Describes which consistency condition `phi` fails, or `None`.
pub(crate) fn inconsistency(phi: &Vec10) -> Option<String> {
    let c = consistency(phi);
    if c.is_consistent() {
        return None;
    }
    let t = triangle_inequalities(phi);
    let detail = match t.principal_moments {
        None => format!("mass {} is not positive", t.mass),
        Some([a, b, c3]) if a + b <= c3 => format!(
            "principal moments about the centre of mass ({a:.6e}, {b:.6e}, {c3:.6e}) violate the triangle inequality J1 + J2 > J3"
        ),
        Some([a, b, c3]) => format!("principal moments ({a:.6e}, {b:.6e}, {c3:.6e}) are on the boundary"),
    };
    Some(format!("{detail}; pseudo-inertia smallest relative eigenvalue {:.3e}", c.relative()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ancestors_follow_the_parent_links() {
        // base - 0 -+- 1 - 3
        //           +- 2 - 4 - 5
        let parents = [None, Some(0), Some(0), Some(1), Some(2), Some(4)];
        let mut b = ModelBuilder::new("tree");
        // A unit mass with unit moments about the joint axes.
        let phi = Vec10::from([1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0]);
        for (i, p) in parents.iter().enumerate() {
            b.add_body(
                format!("b{i}"),
                *p,
                format!("j{i}"),
                JointKind::Revolute,
                Vec3::z(),
                Se3::identity(),
                JointLimits::NONE,
                phi,
            )
            .unwrap();
        }
        let m = b.build(false).unwrap();
        for i in 0..m.nv() {
            let mut walk = Vec::new();
            let mut k = m.parent(i);
            while let Some(j) = k {
                walk.push(j);
                k = m.parent(j);
            }
            assert_eq!(m.ancestors(i), walk.as_slice(), "body {i}");
            for j in 0..m.nv() {
                assert_eq!(m.supports(j, i), j == i || walk.contains(&j));
            }
        }
        assert_eq!(m.ancestors(5), &[4, 2, 0]);
    }
}
