//! `nac.Model` and the dynamics as module-level functions in Pinocchio's
//! style: the model first, its work buffers (`nac_multibody::Data`) kept
//! inside it, so a call allocates nothing but its output array.

use crate::convert::{Array1, Matrix, Vector, matrix_out, model_error, value_error, vector_out};
use crate::input::{self, InputError};
use nac_multibody::batch::SingleLaneAba;
use nac_multibody::{Data, Model, ReferenceFrame, UrdfOptions};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use std::path::PathBuf;

/// A rigid-body model (a tree of `n` one-degree-of-freedom joints) with its
/// work buffers.
#[pyclass(module = "nac", name = "Model")]
pub struct PyModel {
    pub(crate) model: Model,
    pub(crate) data: Data,
    /// The `10 n` adaptation signal of `slotine_li_with_adjoint`.
    b: Vec<f64>,
    /// The simulated plant's forward dynamics, built on the first
    /// [`plant_aba`] call.
    plant: Option<SingleLaneAba>,
}

impl PyModel {
    /// Wraps a model with fresh buffers.
    pub(crate) fn new(model: Model) -> Self {
        let data = Data::new(&model);
        let b = vec![0.0; model.n_params()];
        Self { model, data, b, plant: None }
    }

    /// The plant kernel with the model's current parameters (refilled in
    /// place, or rebuilt when the structure, e.g. gravity, changed).
    fn plant_kernel(&mut self) -> PyResult<&mut SingleLaneAba> {
        match &mut self.plant {
            Some(k) => k.set_model(&self.model).map_err(value_error)?,
            None => self.plant = Some(SingleLaneAba::new(&self.model).map_err(value_error)?),
        }
        Ok(self.plant.as_mut().expect("set above"))
    }

    fn frame(&self, name: &str) -> PyResult<nac_multibody::Frame> {
        self.model.frame(name).ok_or_else(|| {
            let known: Vec<&str> = self.model.frames().iter().map(|f| f.name.as_str()).collect();
            value_error(format!(
                "no frame `{name}` in model `{}` (frames: {}; bodies are frames too)",
                self.model.name(),
                known.join(", ")
            ))
        })
    }
}

#[pymethods]
impl PyModel {
    /// Loads a model from a URDF file.
    ///
    /// Links attached by fixed joints are merged into their parent body and
    /// kept as frames. With `check_consistency`, a link whose inertia is not
    /// physically consistent (pseudo-inertia not positive-definite) is
    /// refused.
    ///
    /// Raises `OSError` (`FileNotFoundError`) if the file cannot be read and
    /// `ValueError` for a malformed or unsupported URDF.
    #[staticmethod]
    #[pyo3(signature = (path, check_consistency = true))]
    fn from_urdf(path: PathBuf, check_consistency: bool) -> PyResult<Self> {
        let model = Model::from_urdf_file_with(&path, &UrdfOptions { check_consistency }).map_err(model_error)?;
        Ok(Self::new(model))
    }

    /// Loads a model from URDF text (named `<string>` in errors).
    #[staticmethod]
    #[pyo3(signature = (text, check_consistency = true))]
    fn from_urdf_string(text: &str, check_consistency: bool) -> PyResult<Self> {
        let model = Model::from_urdf_str(text, &UrdfOptions { check_consistency }).map_err(model_error)?;
        Ok(Self::new(model))
    }

    /// An independent copy (parameters included), with its own buffers.
    fn copy(&self) -> Self {
        Self::new(self.model.clone())
    }

    fn __copy__(&self) -> Self {
        self.copy()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.copy()
    }

    fn __repr__(&self) -> String {
        format!("nac.Model(name={:?}, nv={})", self.model.name(), self.model.nv())
    }

    /// The model's name (the URDF robot name).
    #[getter]
    fn name(&self) -> &str {
        self.model.name()
    }

    /// The number of joints `n`.
    #[getter]
    fn nv(&self) -> usize {
        self.model.nv()
    }

    /// The number of inertial parameters, `10 n`.
    #[getter]
    fn n_params(&self) -> usize {
        self.model.n_params()
    }

    /// The joint names, base to tip (body `i` moves with joint `i`).
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joints().iter().map(|j| j.name.clone()).collect()
    }

    /// The moving bodies' (links') names, in joint order.
    #[getter]
    fn body_names(&self) -> Vec<String> {
        (0..self.model.nv()).map(|i| self.model.body_name(i).to_string()).collect()
    }

    /// The parent body of each body (`None` for the base).
    #[getter]
    fn parents(&self) -> Vec<Option<usize>> {
        self.model.parents().to_vec()
    }

    /// The names of the fixed frames (merged links, tool plates). Body names
    /// are also accepted wherever a frame is asked for.
    #[getter]
    fn frames(&self) -> Vec<String> {
        self.model.frames().iter().map(|f| f.name.clone()).collect()
    }

    /// The inertial parameters `Phi = [phi_0; ...; phi_(n-1)]` (a copy,
    /// length `10 n`), per body
    /// `phi = [m, h_x, h_y, h_z, I_xx, I_yy, I_zz, I_xy, I_yz, I_zx]` with
    /// `h = m c` and `I` about the body frame's origin.
    #[getter]
    fn get_params<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, &self.model.params())
    }

    /// Sets `Phi` (length `10 n`, finite; no consistency check, so that
    /// estimates may leave the consistent set).
    #[setter]
    fn set_params(&mut self, phi: &Bound<'_, PyAny>) -> PyResult<()> {
        let phi = Vector::new(phi, "params")?;
        self.model.set_params(phi.as_slice()).map_err(value_error)
    }

    /// The parameters `phi_i` of body `i` (length 10).
    fn link_params<'py>(&self, py: Python<'py>, i: i64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let i = self.check_body(i)?;
        Ok(vector_out(py, self.model.link_params(i).as_slice()))
    }

    /// Sets `phi_i` of body `i`.
    fn set_link_params(&mut self, i: i64, phi: &Bound<'_, PyAny>) -> PyResult<()> {
        let i = self.check_body(i)?;
        let phi = input::vec10("phi", Vector::new(phi, "phi")?.as_slice())?;
        self.model.set_link_params(i, &phi);
        Ok(())
    }

    /// The joint parameters as an `(n, 3)` array, rows `[Ia, Fv, Fc]`:
    /// armature, viscous and Coulomb friction.
    #[getter]
    fn get_joint_params<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let n = self.model.nv();
        matrix_out(py, n, 3, self.model.joint_param_vector())
    }

    /// Sets the joint parameters from an `(n, 3)` array (finite,
    /// non-negative).
    #[setter]
    fn set_joint_params(&mut self, psi: &Bound<'_, PyAny>) -> PyResult<()> {
        let n = self.model.nv();
        let psi = Matrix::new(psi, "joint_params")?;
        if psi.shape() != [n, 3] {
            return Err(
                InputError::Shape { what: "joint_params", expected: "(nv, 3)", got: psi.shape().to_vec() }.into()
            );
        }
        let mut model = self.model.clone();
        for (j, row) in psi.as_slice().chunks_exact(3).enumerate() {
            model
                .set_joint_params(j, nac_multibody::JointParams::from_array([row[0], row[1], row[2]]))
                .map_err(model_error)?;
        }
        self.model = model;
        Ok(())
    }

    /// Gravity as an acceleration in the base frame (default
    /// `[0, 0, -9.81]`).
    #[getter]
    fn get_gravity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, self.model.gravity().as_slice())
    }

    #[setter]
    fn set_gravity(&mut self, g: &Bound<'_, PyAny>) -> PyResult<()> {
        let g = Vector::new(g, "gravity")?;
        input::check_vector("gravity", g.as_slice(), 3)?;
        self.model.set_gravity(nac_spatial::Vec3::from_column_slice(g.as_slice()));
        Ok(())
    }

    /// The consistency margin of each body: the smallest eigenvalue of its
    /// pseudo-inertia relative to the largest, positive exactly when `phi_i`
    /// is physically consistent.
    fn consistency_margins<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let m: Vec<f64> =
            (0..self.model.nv()).map(|i| nac_spd::consistency(self.model.link_params(i)).relative()).collect();
        vector_out(py, &m)
    }

    /// The 4x4 homogeneous pose `[[R, p], [0, 1]]` of `frame` in the base
    /// frame at joint positions `q`.
    fn frame_pose<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = Vector::new(q, "q")?;
        let f = self.frame(frame)?;
        nac_multibody::forward_kinematics(&self.model, &mut self.data, q.as_slice()).map_err(value_error)?;
        let pose = nac_multibody::frame_pose(&self.data, &f);
        Ok(matrix_out(py, 4, 4, input::mat4_row_major(&pose.to_homogeneous())))
    }

    /// The `6 x n` Jacobian of `frame` at `q`, rows `[omega; v]`: in base
    /// coordinates (the joint screws, velocity of the point at the base
    /// origin), or with `local=True` in the frame's own coordinates.
    #[pyo3(signature = (q, frame, local = false))]
    fn frame_jacobian<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &str,
        local: bool,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = Vector::new(q, "q")?;
        let f = self.frame(frame)?;
        let reference = if local { ReferenceFrame::Local } else { ReferenceFrame::World };
        let j = nac_multibody::frame_jacobian(&self.model, &mut self.data, q.as_slice(), &f, reference)
            .map_err(value_error)?;
        Ok(matrix_out(py, 6, self.model.nv(), input::matrix6x_row_major(j)))
    }
}

impl PyModel {
    /// Body index `i` (a Python `int`, negative ones included) as a `usize`
    /// below the body count.
    fn check_body(&self, i: i64) -> PyResult<usize> {
        match usize::try_from(i) {
            Ok(b) if b < self.model.nv() => Ok(b),
            _ => {
                Err(InputError::Index { what: format!("body index {i} is out of range 0..{}", self.model.nv()) }.into())
            }
        }
    }
}

/// Inverse dynamics `tau = M(q) qdd + C(q, qd) qd + g(q)` (recursive
/// Newton-Euler, O(n)).
#[pyfunction]
pub(crate) fn rnea<'py>(
    py: Python<'py>,
    mut model: PyRefMut<'py, PyModel>,
    q: &Bound<'py, PyAny>,
    qd: &Bound<'py, PyAny>,
    qdd: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (q, qd, qdd) = (Vector::new(q, "q")?, Vector::new(qd, "qd")?, Vector::new(qdd, "qdd")?);
    let m = &mut *model;
    let tau =
        nac_multibody::rnea(&m.model, &mut m.data, q.as_slice(), qd.as_slice(), qdd.as_slice()).map_err(value_error)?;
    Ok(vector_out(py, tau))
}

/// The gravity torques `g(q) = rnea(q, 0, 0)`.
#[pyfunction]
pub(crate) fn gravity<'py>(
    py: Python<'py>,
    mut model: PyRefMut<'py, PyModel>,
    q: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let q = Vector::new(q, "q")?;
    let m = &mut *model;
    let g = nac_multibody::gravity_torques(&m.model, &mut m.data, q.as_slice()).map_err(value_error)?;
    Ok(vector_out(py, g))
}

/// The bias torques `C(q, qd) qd + g(q) = rnea(q, qd, 0)`.
#[pyfunction]
pub(crate) fn nonlinear_effects<'py>(
    py: Python<'py>,
    mut model: PyRefMut<'py, PyModel>,
    q: &Bound<'py, PyAny>,
    qd: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (q, qd) = (Vector::new(q, "q")?, Vector::new(qd, "qd")?);
    let m = &mut *model;
    let h =
        nac_multibody::nonlinear_effects(&m.model, &mut m.data, q.as_slice(), qd.as_slice()).map_err(value_error)?;
    Ok(vector_out(py, h))
}

/// The joint-space mass matrix `M(q)` (composite rigid-body algorithm),
/// full and symmetric, armature on the diagonal.
#[pyfunction]
pub(crate) fn crba<'py>(
    py: Python<'py>,
    mut model: PyRefMut<'py, PyModel>,
    q: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let q = Vector::new(q, "q")?;
    let m = &mut *model;
    let n = m.model.nv();
    let mass = nac_multibody::crba(&m.model, &mut m.data, q.as_slice()).map_err(value_error)?;
    Ok(matrix_out(py, n, n, input::dmatrix_row_major(mass)))
}

/// Forward dynamics `qdd = M(q)^-1 (tau - C(q, qd) qd - g(q))`
/// (articulated-body algorithm, O(n)).
#[pyfunction]
pub(crate) fn aba<'py>(
    py: Python<'py>,
    mut model: PyRefMut<'py, PyModel>,
    q: &Bound<'py, PyAny>,
    qd: &Bound<'py, PyAny>,
    tau: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (q, qd, tau) = (Vector::new(q, "q")?, Vector::new(qd, "qd")?, Vector::new(tau, "tau")?);
    let m = &mut *model;
    let qdd =
        nac_multibody::aba(&m.model, &mut m.data, q.as_slice(), qd.as_slice(), tau.as_slice()).map_err(value_error)?;
    Ok(vector_out(py, qdd))
}

/// Forward dynamics as the simulated plant computes it (`nac.simulate`,
/// nac-control's `Plant`): the lean articulated-body kernel of
/// `nac_multibody::batch` on one lane. Within rounding of [`aba`] (tested to
/// 1e-12 relative). `tau` is the net joint torque: the plant subtracts its
/// friction law from the applied torque first, so a loop that steps with
/// this reproduces `simulate`'s numbers exactly for a truth model without
/// joint friction.
#[pyfunction]
pub(crate) fn plant_aba<'py>(
    py: Python<'py>,
    mut model: PyRefMut<'py, PyModel>,
    q: &Bound<'py, PyAny>,
    qd: &Bound<'py, PyAny>,
    tau: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (q, qd, tau) = (Vector::new(q, "q")?, Vector::new(qd, "qd")?, Vector::new(tau, "tau")?);
    let qdd = model.plant_kernel()?.aba(q.as_slice(), qd.as_slice(), tau.as_slice()).map_err(value_error)?;
    Ok(vector_out(py, qdd))
}

/// The Christoffel-consistent Coriolis matrix `C(q, qd)`: `C(q, qd) qd` is
/// the Coriolis and centrifugal torque and `Mdot - 2 C` is skew-symmetric.
#[pyfunction]
pub(crate) fn coriolis_matrix<'py>(
    py: Python<'py>,
    mut model: PyRefMut<'py, PyModel>,
    q: &Bound<'py, PyAny>,
    qd: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (q, qd) = (Vector::new(q, "q")?, Vector::new(qd, "qd")?);
    let m = &mut *model;
    let n = m.model.nv();
    let c = nac_multibody::coriolis_matrix(&m.model, &mut m.data, q.as_slice(), qd.as_slice()).map_err(value_error)?;
    Ok(matrix_out(py, n, n, input::dmatrix_row_major(c)))
}

/// The inverse-dynamics regressor `Y(q, qd, qdd)`, `n x 10 n`, with
/// `Y @ params == rnea(q, qd, qdd)` (armature excluded).
#[pyfunction]
pub(crate) fn regressor<'py>(
    py: Python<'py>,
    mut model: PyRefMut<'py, PyModel>,
    q: &Bound<'py, PyAny>,
    qd: &Bound<'py, PyAny>,
    qdd: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (q, qd, qdd) = (Vector::new(q, "q")?, Vector::new(qd, "qd")?, Vector::new(qdd, "qdd")?);
    let m = &mut *model;
    let n = m.model.nv();
    let y = nac_multibody::regressor(&m.model, &mut m.data, q.as_slice(), qd.as_slice(), qdd.as_slice())
        .map_err(value_error)?;
    Ok(matrix_out(py, n, 10 * n, input::dmatrix_row_major(y)))
}

/// Slotine-Li inverse dynamics `M(q) a + C(q, qd) v + g(q)` (paper eq. 7
/// without the feedback term).
#[pyfunction]
pub(crate) fn slotine_li<'py>(
    py: Python<'py>,
    mut model: PyRefMut<'py, PyModel>,
    q: &Bound<'py, PyAny>,
    qd: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    a: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (q, qd) = (Vector::new(q, "q")?, Vector::new(qd, "qd")?);
    let (v, a) = (Vector::new(v, "v")?, Vector::new(a, "a")?);
    let m = &mut *model;
    let tau = nac_multibody::slotine_li(&m.model, &mut m.data, q.as_slice(), qd.as_slice(), v.as_slice(), a.as_slice())
        .map_err(value_error)?;
    Ok(vector_out(py, tau))
}

/// The Slotine-Li regressor `Y(q, qd, a, v)`, `n x 10 n`, with
/// `Y @ params == M(q) a + C(q, qd) v + g(q)` (armature excluded).
#[pyfunction]
pub(crate) fn slotine_li_regressor<'py>(
    py: Python<'py>,
    mut model: PyRefMut<'py, PyModel>,
    q: &Bound<'py, PyAny>,
    qd: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    a: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (q, qd) = (Vector::new(q, "q")?, Vector::new(qd, "qd")?);
    let (v, a) = (Vector::new(v, "v")?, Vector::new(a, "a")?);
    let m = &mut *model;
    let n = m.model.nv();
    let y = nac_multibody::slotine_li_regressor(
        &m.model,
        &mut m.data,
        q.as_slice(),
        qd.as_slice(),
        v.as_slice(),
        a.as_slice(),
    )
    .map_err(value_error)?;
    Ok(matrix_out(py, n, 10 * n, input::dmatrix_row_major(y)))
}

/// Slotine-Li torques together with the adaptation signal
/// `b = Y(q, qd, a, v)^T r` in one O(n) pass, without forming `Y`.
#[pyfunction]
pub(crate) fn slotine_li_with_adjoint<'py>(
    py: Python<'py>,
    mut model: PyRefMut<'py, PyModel>,
    q: &Bound<'py, PyAny>,
    qd: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    a: &Bound<'py, PyAny>,
    r: &Bound<'py, PyAny>,
) -> PyResult<(Array1<'py>, Array1<'py>)> {
    let (q, qd) = (Vector::new(q, "q")?, Vector::new(qd, "qd")?);
    let (v, a, r) = (Vector::new(v, "v")?, Vector::new(a, "a")?, Vector::new(r, "r")?);
    let m = &mut *model;
    let tau = nac_multibody::slotine_li_with_adjoint(
        &m.model,
        &mut m.data,
        q.as_slice(),
        qd.as_slice(),
        v.as_slice(),
        a.as_slice(),
        r.as_slice(),
        &mut m.b,
    )
    .map_err(value_error)?;
    Ok((vector_out(py, tau), vector_out(py, &m.b)))
}

/// Kinetic energy `1/2 qd^T M(q) qd` (bodies and rotors).
#[pyfunction]
pub(crate) fn kinetic_energy(
    mut model: PyRefMut<'_, PyModel>,
    q: &Bound<'_, PyAny>,
    qd: &Bound<'_, PyAny>,
) -> PyResult<f64> {
    let (q, qd) = (Vector::new(q, "q")?, Vector::new(qd, "qd")?);
    let m = &mut *model;
    nac_multibody::kinetic_energy(&m.model, &mut m.data, q.as_slice(), qd.as_slice()).map_err(value_error)
}

/// Potential energy `-g . sum_i m_i c_i` (zero at the base origin).
#[pyfunction]
pub(crate) fn potential_energy(mut model: PyRefMut<'_, PyModel>, q: &Bound<'_, PyAny>) -> PyResult<f64> {
    let q = Vector::new(q, "q")?;
    let m = &mut *model;
    nac_multibody::potential_energy(&m.model, &mut m.data, q.as_slice()).map_err(value_error)
}
