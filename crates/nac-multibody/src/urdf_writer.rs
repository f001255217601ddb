//! Writing a [`Model`] as URDF text (no file I/O: the caller writes the
//! string). Reading it back with `Model::from_urdf_str` gives the same
//! mechanism and parameters.
//!
//! - Each body becomes a link whose `<inertial>` holds its `phi`: mass
//!   `m`, centre of mass `c = h / m` as the origin (`rpy` zero), and the
//!   inertia about the centre of mass in link axes,
//!   `I_C = I_O - m (|c|^2 1 - c c^T)` (parallel-axis theorem).
//! - Each joint keeps its name, type (`revolute`, `continuous` when it has
//!   no position limits, `prismatic`), placement (`xyz`, `rpy`), axis, limits
//!   and `<dynamics damping friction>` (viscous and Coulomb friction; URDF
//!   has no armature, which is lost).
//! - Fixed frames become massless links on `fixed` joints named
//!   `<frame>_fixed`. Links merged through fixed joints on loading are
//!   written merged: their inertia is in their body's.

use crate::error::ModelError;
use crate::{JointKind, Model};
use nac_spatial::{Se3, Vec10, rpy_from_rotation};
use std::fmt::Write;

/// Escapes the five XML special characters.
fn xml(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;").replace('\'', "&apos;")
}

fn origin(x: &Se3) -> String {
    let rpy = rpy_from_rotation(&x.rot);
    format!(
        "<origin xyz=\"{:e} {:e} {:e}\" rpy=\"{:e} {:e} {:e}\"/>",
        x.trans.x, x.trans.y, x.trans.z, rpy.x, rpy.y, rpy.z
    )
}

/// The `<inertial>` element of `phi`.
fn inertial(model: &Model, body: usize, phi: &Vec10) -> Result<String, ModelError> {
    let m = phi[0];
    if !(m.is_finite() && m > 0.0) {
        return Err(ModelError::InconsistentInertia {
            origin: model.name().to_string(),
            link: model.body_name(body).to_string(),
            condition: format!("mass {m} is not positive; URDF needs a positive mass to place the centre of mass"),
        });
    }
    let c = nac_spatial::Vec3::new(phi[1], phi[2], phi[3]) / m;
    // I_O in the order xx, yy, zz, xy, yz, zx; I_C = I_O - m (|c|^2 1 - c c^T).
    let c2 = c.norm_squared();
    let ixx = phi[4] - m * (c2 - c.x * c.x);
    let iyy = phi[5] - m * (c2 - c.y * c.y);
    let izz = phi[6] - m * (c2 - c.z * c.z);
    let ixy = phi[7] + m * c.x * c.y;
    let iyz = phi[8] + m * c.y * c.z;
    let izx = phi[9] + m * c.z * c.x;
    Ok(format!(
        "    <inertial>\n      <origin xyz=\"{:e} {:e} {:e}\" rpy=\"0 0 0\"/>\n      <mass value=\"{m:e}\"/>\n      <inertia ixx=\"{ixx:e}\" ixy=\"{ixy:e}\" ixz=\"{izx:e}\" iyy=\"{iyy:e}\" iyz=\"{iyz:e}\" izz=\"{izz:e}\"/>\n    </inertial>\n",
        c.x, c.y, c.z
    ))
}

impl Model {
    /// The model as URDF text (module docs of `urdf_writer`): every body's
    /// current parameters as its `<inertial>`, so an estimate or an
    /// identified model can be saved and loaded back.
    ///
    /// # Errors
    /// [`ModelError::InconsistentInertia`] naming the link if a body's mass
    /// is not positive (URDF cannot express it).
    pub fn to_urdf_string(&self) -> Result<String, ModelError> {
        let mut s = String::new();
        let _ = writeln!(s, "<?xml version=\"1.0\"?>\n<robot name=\"{}\">", xml(self.name()));
        let _ = writeln!(s, "  <link name=\"{}\"/>", xml(self.base_name()));
        let parent_name = |p: Option<usize>| match p {
            Some(b) => self.body_name(b).to_string(),
            None => self.base_name().to_string(),
        };
        for i in 0..self.nv() {
            let _ = write!(
                s,
                "  <link name=\"{}\">\n{}  </link>\n",
                xml(self.body_name(i)),
                inertial(self, i, self.link_params(i))?
            );
            let j = self.joint(i);
            let l = &j.limits;
            let kind = match j.kind {
                JointKind::Prismatic => "prismatic",
                JointKind::Revolute if l.lower.is_finite() && l.upper.is_finite() => "revolute",
                JointKind::Revolute => "continuous",
            };
            let a = j.axis();
            let _ = writeln!(s, "  <joint name=\"{}\" type=\"{kind}\">", xml(&j.name));
            let _ = writeln!(
                s,
                "    <parent link=\"{}\"/>\n    <child link=\"{}\"/>",
                xml(&parent_name(self.parent(i))),
                xml(self.body_name(i))
            );
            let _ = writeln!(s, "    {}\n    <axis xyz=\"{:e} {:e} {:e}\"/>", origin(&j.placement), a.x, a.y, a.z);
            let fin = |x: f64| if x.is_finite() { x } else { 0.0 };
            let (lo, hi) = if kind == "continuous" { (0.0, 0.0) } else { (fin(l.lower), fin(l.upper)) };
            let _ = writeln!(
                s,
                "    <limit lower=\"{lo:e}\" upper=\"{hi:e}\" velocity=\"{:e}\" effort=\"{:e}\"/>",
                fin(l.velocity),
                fin(l.effort)
            );
            let p = self.joint_params(i);
            if p.viscous != 0.0 || p.coulomb != 0.0 {
                let _ = writeln!(s, "    <dynamics damping=\"{:e}\" friction=\"{:e}\"/>", p.viscous, p.coulomb);
            }
            let _ = writeln!(s, "  </joint>");
        }
        for f in self.frames() {
            let _ = writeln!(s, "  <link name=\"{}\"/>", xml(&f.name));
            let _ = writeln!(s, "  <joint name=\"{}_fixed\" type=\"fixed\">", xml(&f.name));
            let _ = writeln!(
                s,
                "    <parent link=\"{}\"/>\n    <child link=\"{}\"/>",
                xml(&parent_name(f.body)),
                xml(&f.name)
            );
            let _ = writeln!(s, "    {}\n  </joint>", origin(&f.placement));
        }
        s.push_str("</robot>\n");
        Ok(s)
    }
}
