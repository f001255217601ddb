//! Loading a [`Model`] from URDF (with urdf-rs). This is the only module of
//! the workspace's core crates that reads files.
//!
//! Conventions handled here (several libraries have shipped bugs on them):
//! - `<inertial><origin xyz rpy>`: the centre of mass is at `xyz` in the link
//!   frame and the `<inertia>` is about the centre of mass in the frame
//!   rotated by `rpy`. The link's `phi` (inertia about the link origin, in
//!   link axes) is `f^-1(T f(phi_C) T^T)` with `T` the pose `(xyz, rpy)`.
//! - Elements without effect on the dynamics (`visual`, `collision`,
//!   `material`, `texture`, `gazebo`, `transmission`, `sensor`, ...: see
//!   [`IGNORED_ELEMENTS`]) are cut out before parsing, whatever they hold, so
//!   they never stop a load ([`filter`]).
//! - A missing `<inertial>` reads as mass 0 in urdf-rs. A moving body without
//!   inertia loads (multi-axis joints built from revolute joints joined by
//!   massless links are common) and is reported in the [`UrdfReport`]; only a
//!   joint that moves no inertia at all is refused
//!   ([`ModelError::SingularJoint`], see [`crate::ModelBuilder::build`]).
//! - `<mimic>` joints load as independent joints (as in Pinocchio and
//!   urdfdom) and are listed in the report. `floating` and `planar` joints
//!   are refused naming the joint: models have a fixed base.
//! - A missing `<axis>` is `(1, 0, 0)` (the URDF default); axes are normalised.
//! - Links attached by `fixed` joints are merged into their parent body, their
//!   inertias added with `T P T^T`, and kept as named [`crate::Frame`]s.
//! - Trees with branches load; every link must be reachable from one root.
//! - A joint's `<dynamics damping friction>` becomes its viscous (`Fv`) and
//!   Coulomb (`Fc`) friction ([`crate::JointParams`]); negative values are
//!   refused naming the joint. URDF has no armature field.

mod filter;
mod report;

pub use filter::IGNORED_ELEMENTS;
pub use report::{BodySummary, JointSummary, MimicSummary, NEAR_INCONSISTENT_MARGIN, UrdfReport, UrdfWarning};

use crate::error::ModelError;
use crate::joint::{JointKind, JointLimits, JointParams};
use crate::model::{Model, ModelBuilder};
use nac_spatial::{Se3, Vec3, Vec10};
use nac_spd::transform_params;
use std::collections::HashMap;
use std::path::Path;

/// Options of the URDF loader.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct UrdfOptions {
    /// Refuse links whose (merged) inertia is not physically consistent.
    /// Many shipped models are slightly inconsistent; set `false` to load
    /// them anyway. Default `true`.
    pub check_consistency: bool,
}

impl Default for UrdfOptions {
    fn default() -> Self {
        Self { check_consistency: true }
    }
}

impl Model {
    /// Loads a model from a URDF file with the default [`UrdfOptions`].
    ///
    /// # Errors
    /// A [`ModelError`] naming the file and the link or joint at fault.
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Model, ModelError> {
        Self::from_urdf_file_with(path, &UrdfOptions::default())
    }

    /// Loads a model from a URDF file.
    ///
    /// # Errors
    /// A [`ModelError`] naming the file and the link or joint at fault.
    pub fn from_urdf_file_with(path: impl AsRef<Path>, options: &UrdfOptions) -> Result<Model, ModelError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path)
            .map_err(|source| ModelError::Unreadable { path: path.to_path_buf(), source })?;
        parse(&text, &path.display().to_string(), options)
    }

    /// Loads a model from URDF text (named `<string>` in errors).
    ///
    /// # Errors
    /// A [`ModelError`] naming the link or joint at fault.
    pub fn from_urdf_str(text: &str, options: &UrdfOptions) -> Result<Model, ModelError> {
        parse(text, "<string>", options)
    }

    /// Loads a model from a URDF file and reports what the loader made of it
    /// (joints, masses, consistency margins, warnings).
    ///
    /// # Errors
    /// A [`ModelError`] naming the file and the link or joint at fault.
    pub fn from_urdf_file_reported(
        path: impl AsRef<Path>,
        options: &UrdfOptions,
    ) -> Result<(Model, UrdfReport), ModelError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path)
            .map_err(|source| ModelError::Unreadable { path: path.to_path_buf(), source })?;
        parse_reported(&text, &path.display().to_string(), options)
    }

    /// [`Model::from_urdf_file_reported`] for URDF text (named `<string>`).
    ///
    /// # Errors
    /// A [`ModelError`] naming the link or joint at fault.
    pub fn from_urdf_str_reported(text: &str, options: &UrdfOptions) -> Result<(Model, UrdfReport), ModelError> {
        parse_reported(text, "<string>", options)
    }
}

fn vec3(v: &urdf_rs::Vec3) -> Vec3 {
    Vec3::new(v.0[0], v.0[1], v.0[2])
}

fn pose(p: &urdf_rs::Pose) -> Se3 {
    Se3::from_xyz_rpy(vec3(&p.xyz), vec3(&p.rpy))
}

fn finite_pose(p: &urdf_rs::Pose) -> bool {
    p.xyz.0.iter().chain(p.rpy.0.iter()).all(|x| x.is_finite())
}

/// `phi` of a URDF `<inertial>`, about the link origin in link axes.
fn link_params(inertial: &urdf_rs::Inertial) -> Vec10 {
    let i = &inertial.inertia;
    let m = inertial.mass.value;
    // Parameters about the centre of mass, in the inertial frame.
    let phi_c = Vec10::from([m, 0.0, 0.0, 0.0, i.ixx, i.iyy, i.izz, i.ixy, i.iyz, i.ixz]);
    transform_params(&pose(&inertial.origin), &phi_c)
}

fn parse(text: &str, origin: &str, options: &UrdfOptions) -> Result<Model, ModelError> {
    parse_reported(text, origin, options).map(|(m, _)| m)
}

fn parse_reported(text: &str, origin: &str, options: &UrdfOptions) -> Result<(Model, UrdfReport), ModelError> {
    let filtered = filter::strip_ignored(text).map_err(|e| ModelError::Parse {
        origin: origin.to_string(),
        message: format!("line {}: {}", e.line, e.message),
    })?;
    let robot = urdf_rs::read_from_string(&filtered.text)
        .map_err(|e| ModelError::Parse { origin: origin.to_string(), message: e.to_string() })?;
    let o = || origin.to_string();

    // Names.
    let mut link_index: HashMap<&str, usize> = HashMap::new();
    for (k, l) in robot.links.iter().enumerate() {
        if link_index.insert(l.name.as_str(), k).is_some() {
            return Err(ModelError::DuplicateName { origin: o(), kind: "link", name: l.name.clone() });
        }
    }
    let mut joint_names: HashMap<&str, ()> = HashMap::new();
    for j in &robot.joints {
        if joint_names.insert(j.name.as_str(), ()).is_some() {
            return Err(ModelError::DuplicateName { origin: o(), kind: "joint", name: j.name.clone() });
        }
    }
    if robot.links.is_empty() {
        return Err(ModelError::Empty { origin: o() });
    }

    // Parent joint of each link; children of each link, in file order.
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (k, j) in robot.joints.iter().enumerate() {
        let p = *link_index.get(j.parent.link.as_str()).ok_or_else(|| ModelError::UnknownLink {
            origin: o(),
            joint: j.name.clone(),
            link: j.parent.link.clone(),
        })?;
        let c = *link_index.get(j.child.link.as_str()).ok_or_else(|| ModelError::UnknownLink {
            origin: o(),
            joint: j.name.clone(),
            link: j.child.link.clone(),
        })?;
        if let Some(prev) = parent_joint[c] {
            return Err(ModelError::Loop {
                origin: o(),
                link: j.child.link.clone(),
                problem: format!(
                    "is the child of two joints, `{}` and `{}` (a closed loop; only trees are supported)",
                    robot.joints[prev].name, j.name
                ),
            });
        }
        parent_joint[c] = Some(k);
        children[p].push(k);
        match j.joint_type {
            urdf_rs::JointType::Revolute
            | urdf_rs::JointType::Continuous
            | urdf_rs::JointType::Prismatic
            | urdf_rs::JointType::Fixed => {}
            ref other => {
                return Err(ModelError::UnsupportedJoint {
                    origin: o(),
                    joint: j.name.clone(),
                    kind: format!("{other:?}").to_lowercase(),
                });
            }
        }
        if !finite_pose(&j.origin) {
            return Err(ModelError::NonFinite { origin: o(), what: "joint origin", name: j.name.clone() });
        }
    }
    let roots: Vec<usize> = (0..robot.links.len()).filter(|&k| parent_joint[k].is_none()).collect();
    if roots.len() != 1 {
        return Err(ModelError::Roots {
            origin: o(),
            roots: roots.iter().map(|&k| robot.links[k].name.clone()).collect(),
        });
    }
    let root = roots[0];

    // Depth-first from the root: parents before children.
    let mut builder = ModelBuilder::new(robot.name.clone()).origin(origin).base_name(robot.links[root].name.clone());
    // For each link: the body it is rigidly part of, and its pose in that body.
    let mut anchor: Vec<Option<(Option<usize>, Se3)>> = vec![None; robot.links.len()];
    anchor[root] = Some((None, Se3::identity()));
    let mut stack: Vec<usize> = children[root].iter().rev().copied().collect();
    let mut visited = 1usize;
    let mut base_mass = robot.links[root].inertial.mass.value;
    let mut joints: Vec<JointSummary> = Vec::new();
    let mut merged: Vec<Vec<String>> = Vec::new();
    let mut warnings: Vec<UrdfWarning> = Vec::new();
    while let Some(k) = stack.pop() {
        let j = &robot.joints[k];
        let p = link_index[j.parent.link.as_str()];
        let c = link_index[j.child.link.as_str()];
        let (body, at) = anchor[p].expect("parents are visited first");
        let placement = at * pose(&j.origin);
        let link = &robot.links[c];
        let inertial = &link.inertial;
        let inertia_values = [
            inertial.mass.value,
            inertial.inertia.ixx,
            inertial.inertia.ixy,
            inertial.inertia.ixz,
            inertial.inertia.iyy,
            inertial.inertia.iyz,
            inertial.inertia.izz,
        ];
        if !inertia_values.iter().all(|x| x.is_finite()) || !finite_pose(&inertial.origin) {
            return Err(ModelError::NonFinite { origin: o(), what: "inertial", name: link.name.clone() });
        }
        let phi = link_params(inertial);
        visited += 1;
        match j.joint_type {
            urdf_rs::JointType::Fixed => {
                builder.add_frame(link.name.clone(), body, placement)?;
                let into = match body {
                    Some(b) => {
                        builder.add_params(b, &transform_params(&placement, &phi));
                        merged[b].push(link.name.clone());
                        joints_body_name(&joints, b)
                    }
                    None => {
                        base_mass += inertial.mass.value;
                        robot.links[root].name.clone()
                    }
                };
                warnings.push(UrdfWarning::MergedFixedLink { link: link.name.clone(), into });
                anchor[c] = Some((body, placement));
            }
            ref t => {
                let (kind, limits, kind_name) = match t {
                    urdf_rs::JointType::Prismatic => (JointKind::Prismatic, limits_of(&j.limit, false), "prismatic"),
                    urdf_rs::JointType::Continuous => (JointKind::Revolute, limits_of(&j.limit, true), "continuous"),
                    _ => (JointKind::Revolute, limits_of(&j.limit, false), "revolute"),
                };
                let mimic = j.mimic.as_ref().map(|m| MimicSummary {
                    joint: m.joint.clone(),
                    multiplier: m.multiplier.unwrap_or(1.0),
                    offset: m.offset.unwrap_or(0.0),
                });
                if let Some(m) = &mimic {
                    warnings.push(UrdfWarning::MimicJoint { joint: j.name.clone(), mimics: m.joint.clone() });
                }
                joints.push(JointSummary {
                    name: j.name.clone(),
                    kind: kind_name,
                    parent: body.map_or_else(|| robot.links[root].name.clone(), |b| joints_body_name(&joints, b)),
                    child: link.name.clone(),
                    limits: (limits.lower, limits.upper),
                    mimic,
                });
                merged.push(Vec::new());
                let axis = vec3(&j.axis.xyz);
                let index =
                    builder.add_body(link.name.clone(), body, j.name.clone(), kind, axis, placement, limits, phi)?;
                if let Some(d) = &j.dynamics {
                    // URDF has no armature field; it comes from code or experiment files.
                    builder.set_joint_params(
                        index,
                        JointParams { armature: 0.0, viscous: d.damping, coulomb: d.friction },
                    )?;
                }
                anchor[c] = Some((Some(index), Se3::identity()));
            }
        }
        stack.extend(children[c].iter().rev().copied());
    }
    if visited != robot.links.len() {
        let lost = (0..robot.links.len()).find(|&k| anchor[k].is_none()).expect("some link was not visited");
        return Err(ModelError::Loop {
            origin: o(),
            link: robot.links[lost].name.clone(),
            problem: format!("is not reachable from the root `{}`: its joints form a cycle", robot.links[root].name),
        });
    }
    let model = builder.build(options.check_consistency)?;
    let mut bodies = Vec::with_capacity(model.nv());
    for (i, merged) in merged.into_iter().enumerate() {
        let phi = model.link_params(i);
        let name = model.body_name(i).to_string();
        let massless = phi.iter().all(|x| *x == 0.0);
        let margin = (!massless).then(|| nac_spd::consistency(phi).relative());
        let triangle_margin = nac_spd::triangle_inequalities(phi).relative_margin();
        let com = if phi[0] != 0.0 { [phi[1] / phi[0], phi[2] / phi[0], phi[3] / phi[0]] } else { [0.0; 3] };
        if massless {
            warnings.push(UrdfWarning::MasslessBody { link: name.clone() });
        } else {
            let t = triangle_margin.unwrap_or(f64::NAN);
            let inconsistent = margin.is_some_and(|m| m.is_nan() || m <= 0.0);
            if inconsistent || t.is_nan() || t < NEAR_INCONSISTENT_MARGIN {
                warnings.push(UrdfWarning::NearlyInconsistent { link: name.clone(), margin: t });
            }
        }
        bodies.push(BodySummary { name, mass: phi[0], com, margin, triangle_margin, merged });
    }
    let report = UrdfReport {
        robot: robot.name.clone(),
        origin: origin.to_string(),
        base: robot.links[root].name.clone(),
        joints,
        bodies,
        base_mass,
        ignored: filtered.dropped,
        warnings,
    };
    Ok((model, report))
}

/// The name of body `b` (the child link of the `b`-th moving joint).
fn joints_body_name(joints: &[JointSummary], b: usize) -> String {
    joints[b].child.clone()
}

fn limits_of(l: &urdf_rs::JointLimit, continuous: bool) -> JointLimits {
    let (lower, upper) = if continuous { (f64::NEG_INFINITY, f64::INFINITY) } else { (l.lower, l.upper) };
    JointLimits { lower, upper, velocity: l.velocity, effort: l.effort }
}
