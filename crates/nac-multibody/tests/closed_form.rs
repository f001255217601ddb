//! The planar two-link arm against its textbook closed form (Spong, Hutchinson
//! and Vidyasagar, *Robot Modeling and Control*, sec. 7.4), with the
//! parameters written in `assets/robots/planar2.urdf`.

mod common;

use common::*;
use nac_multibody::*;
use nalgebra::{DMatrix, DVector};

const G: f64 = 9.81;
const M1: f64 = 1.0;
const M2: f64 = 0.5;
const L1: f64 = 1.0;
const LC1: f64 = 0.5;
const LC2: f64 = 0.4;
const I1: f64 = 1.0 / 12.0;
const I2: f64 = 0.5 * 0.8 * 0.8 / 12.0;

fn closed_form(q: &[f64], qd: &[f64]) -> (DMatrix<f64>, DMatrix<f64>, DVector<f64>) {
    let (c2, s2) = (q[1].cos(), q[1].sin());
    let m11 = M1 * LC1 * LC1 + I1 + M2 * (L1 * L1 + LC2 * LC2 + 2.0 * L1 * LC2 * c2) + I2;
    let m12 = M2 * (LC2 * LC2 + L1 * LC2 * c2) + I2;
    let m22 = M2 * LC2 * LC2 + I2;
    let h = M2 * L1 * LC2 * s2;
    let m = DMatrix::from_row_slice(2, 2, &[m11, m12, m12, m22]);
    let c = DMatrix::from_row_slice(2, 2, &[-h * qd[1], -h * (qd[0] + qd[1]), h * qd[0], 0.0]);
    let c1 = q[0].cos();
    let c12 = (q[0] + q[1]).cos();
    let g = DVector::from_vec(vec![G * ((M1 * LC1 + M2 * L1) * c1 + M2 * LC2 * c12), G * M2 * LC2 * c12]);
    (m, c, g)
}

#[test]
fn planar_arm_matches_closed_form() {
    let model = Model::from_urdf_file(asset("planar2.urdf")).unwrap();
    assert_eq!(model.nv(), 2);
    let mut data = Data::new(&model);
    let mut r = rng(2);
    for _ in 0..100 {
        let q = uniform_vec(&mut r, 2, 3.1);
        let qd = uniform_vec(&mut r, 2, 3.0);
        let (m, c, g) = closed_form(&q, &qd);
        let m_ours = crba(&model, &mut data, &q).unwrap().clone();
        assert!((&m_ours - &m).abs().max() < 1e-12, "M: {m_ours} vs {m}");
        let c_ours = coriolis_matrix(&model, &mut data, &q, &qd).unwrap().clone();
        assert!((&c_ours - &c).abs().max() < 1e-12, "C: {c_ours} vs {c}");
        let g_ours = gravity_torques(&model, &mut data, &q).unwrap().to_vec();
        assert!(max_diff(&g_ours, g.as_slice()) < 1e-12, "g: {g_ours:?} vs {g}");
    }
}

#[test]
fn planar_arm_at_rest_hangs_with_closed_form_torque() {
    // Horizontal arm at rest: tau = g(q) = g ((m1 lc1 + m2 l1) + m2 lc2, m2 lc2).
    let model = Model::from_urdf_file(asset("planar2.urdf")).unwrap();
    let mut data = Data::new(&model);
    let tau = rnea(&model, &mut data, &[0.0, 0.0], &[0.0, 0.0], &[0.0, 0.0]).unwrap();
    assert!((tau[0] - G * (M1 * LC1 + M2 * L1 + M2 * LC2)).abs() < 1e-12);
    assert!((tau[1] - G * M2 * LC2).abs() < 1e-12);
    // Pointing straight up: no gravity torque.
    let up = [std::f64::consts::FRAC_PI_2, 0.0];
    let tau = gravity_torques(&model, &mut data, &up).unwrap();
    assert!(tau[0].abs() < 1e-12 && tau[1].abs() < 1e-12);
}

#[test]
fn planar_arm_with_armature_matches_closed_form() {
    // Rotors with reflected inertias Ia = (0.3, 0.2): M = M_rigid + diag(Ia),
    // C and g unchanged, and ABA solves the closed-form equations of motion.
    let mut model = Model::from_urdf_file(asset("planar2.urdf")).unwrap();
    let ia = [0.3, 0.2];
    for (j, a) in ia.iter().enumerate() {
        model.set_joint_params(j, JointParams { armature: *a, viscous: 0.0, coulomb: 0.0 }).unwrap();
    }
    let mut data = Data::new(&model);
    let mut r = rng(3);
    for _ in 0..100 {
        let q = uniform_vec(&mut r, 2, 3.1);
        let qd = uniform_vec(&mut r, 2, 3.0);
        let tau = uniform_vec(&mut r, 2, 5.0);
        let (mut m, c, g) = closed_form(&q, &qd);
        m[(0, 0)] += ia[0];
        m[(1, 1)] += ia[1];
        let m_ours = crba(&model, &mut data, &q).unwrap().clone();
        assert!((&m_ours - &m).abs().max() < 1e-12, "M: {m_ours} vs {m}");
        let rhs = DVector::from_vec(tau.clone()) - &c * DVector::from_vec(qd.clone()) - &g;
        let qdd = m.clone().lu().solve(&rhs).unwrap();
        let qdd_ours = aba(&model, &mut data, &q, &qd, &tau).unwrap().to_vec();
        assert!(max_diff(&qdd_ours, qdd.as_slice()) < 1e-11, "qdd: {qdd_ours:?} vs {qdd}");
        let ke = kinetic_energy(&model, &mut data, &q, &qd).unwrap();
        let qdv = DVector::from_vec(qd.clone());
        assert!((ke - 0.5 * qdv.dot(&(&m * &qdv))).abs() < 1e-12);
    }
}
