//! The momentum regressors and the filtered regressor: identities on random
//! states, and `W Phi = tau_f` along a closed-loop trajectory with the
//! residual shrinking as the second power of the sample period.

mod common;

use common::*;
use nac_multibody::*;
use nalgebra::{DMatrix, DVector};

const SIGN: SignFunction = SignFunction::Tanh { velocity_scale: 0.05 };

/// `[Phi; Psi]` of a model.
fn full_params(model: &Model) -> Vec<f64> {
    let mut p = model.params();
    p.extend(model.joint_param_vector());
    p
}

fn times(y: &DMatrix<f64>, phi: &[f64]) -> Vec<f64> {
    (y * DVector::from_column_slice(phi)).as_slice().to_vec()
}

#[test]
fn momentum_regressors_give_m_qd_and_minus_c_transpose_qd_plus_g() {
    for (name, original) in test_models() {
        let mut r = rng(0x5EED);
        let mut model = original.clone();
        for trial in 0..30 {
            match trial % 3 {
                0 => model = original.clone(),
                1 => randomize_params(&mut model, &mut r),
                _ => randomize_joint_params(&mut model, &mut r),
            }
            let n = model.nv();
            let (q, qd) = (uniform_vec(&mut r, n, 3.0), uniform_vec(&mut r, n, 2.0));
            let mut data = Data::new(&model);
            let m = crba(&model, &mut data, &q).unwrap().clone();
            let c = coriolis_matrix(&model, &mut data, &q, &qd).unwrap().clone();
            let g = gravity_torques(&model, &mut data, &q).unwrap().to_vec();
            let mut fr = vec![0.0; n];
            friction_torques(&model, &qd, SIGN, &mut fr).unwrap();
            let qdv = DVector::from_column_slice(&qd);
            let p = (&m * &qdv).as_slice().to_vec();
            let rest: Vec<f64> = (0..n).map(|j| -(c.transpose() * &qdv)[j] + g[j] + fr[j]).collect();

            let mut y = MomentumRegressor::new(&model, Some(SIGN)).unwrap();
            y.compute(&model, &mut data, &q, &qd).unwrap();
            let phi = full_params(&model);
            let scale = 1.0 + max_abs(&p) + max_abs(&rest);
            assert!(max_diff(&times(y.momentum(), &phi), &p) < 1e-11 * scale, "{name} trial {trial}: Y_p");
            assert!(max_diff(&times(y.rest(), &phi), &rest) < 1e-11 * scale, "{name} trial {trial}: Y_c");

            // Without joint columns: the rigid bodies alone.
            let mut bodies = model.clone();
            clear_joint_params(&mut bodies);
            let mb = crba(&bodies, &mut data, &q).unwrap().clone();
            let mut y = MomentumRegressor::new(&bodies, None).unwrap();
            assert_eq!(y.cols(), 10 * n);
            y.compute(&bodies, &mut data, &q, &qd).unwrap();
            let pb = (&mb * &qdv).as_slice().to_vec();
            let rb: Vec<f64> = (0..n).map(|j| -(c.transpose() * &qdv)[j] + g[j]).collect();
            let phi = bodies.params();
            assert!(max_diff(&times(y.momentum(), &phi), &pb) < 1e-11 * scale, "{name} trial {trial}: Y_p bodies");
            assert!(max_diff(&times(y.rest(), &phi), &rb) < 1e-11 * scale, "{name} trial {trial}: Y_c bodies");
        }
    }
}

#[test]
fn c_transpose_qd_vanishes_for_one_joint_and_momentum_is_linear_in_qd() {
    // One revolute joint: M is constant, so C = 0 and Y_c Phi = g.
    let model = Model::from_urdf_file(asset("planar2.urdf")).unwrap();
    let mut data = Data::new(&model);
    let mut y = MomentumRegressor::new(&model, None).unwrap();
    let q = [0.4, -1.1];
    y.compute(&model, &mut data, &q, &[0.7, 0.0]).unwrap();
    let p1 = y.momentum().clone();
    y.compute(&model, &mut data, &q, &[1.4, 0.0]).unwrap();
    assert!((y.momentum() - &p1 * 2.0).norm() < 1e-12 * p1.norm());
    // Column of the first body in the first row: no dependence on q for Y_c's velocity part.
    let g = gravity_torques(&model, &mut data, &q).unwrap().to_vec();
    y.compute(&model, &mut data, &q, &[0.0, 0.0]).unwrap();
    assert!(max_diff(&times(y.rest(), &model.params()), &g) < 1e-12);
    assert_eq!(y.momentum().norm(), 0.0);
}

/// A closed loop of the WAM: PD plus gravity compensation around a sum of
/// sines, the torque held for `h` seconds, the plant integrated by RK4 in
/// 20 substeps per period. Returns the worst `|W Phi - tau_f|` relative to
/// the largest `|tau_f|`, after the first 0.2 s.
fn closed_loop_residual(model: &Model, h: f64, bandwidth: f64) -> f64 {
    let n = model.nv();
    let mut data = Data::new(model);
    let mut filt = FilteredRegressor::new(model, bandwidth, h, Some(SIGN)).unwrap();
    let phi = full_params(model);
    let reference = |t: f64, k: usize| {
        let w = 1.0 + 0.3 * k as f64;
        (0.5 * (w * t).sin() + 0.2 * (2.3 * w * t).cos(), 0.5 * w * (w * t).cos() - 0.46 * w * (2.3 * w * t).sin())
    };
    let mut q: Vec<f64> = (0..n).map(|k| reference(0.0, k).0).collect();
    let mut qd = vec![0.0; n];
    let mut tau = vec![0.0; n];
    let mut fr = vec![0.0; n];
    let mut e = vec![0.0; n];
    let steps = (1.5 / h).round() as usize;
    let sub = 20;
    let dt = h / sub as f64;
    let (mut worst, mut largest) = (0.0f64, 0.0f64);
    // Forward dynamics with friction as an external torque.
    let accel = |data: &mut Data, q: &[f64], qd: &[f64], tau: &[f64], fr: &mut [f64]| -> Vec<f64> {
        friction_torques(model, qd, SIGN, fr).unwrap();
        let net: Vec<f64> = tau.iter().zip(fr.iter()).map(|(t, f)| t - f).collect();
        aba(model, data, q, qd, &net).unwrap().to_vec()
    };
    for k in 0..=steps {
        let t = k as f64 * h;
        // Sample at t: the filter takes the torque held over the last interval.
        filt.update(model, &mut data, &q, &qd, &tau).unwrap();
        filt.prediction_error(&phi, &mut e).unwrap();
        if t > 0.2 {
            worst = worst.max(max_abs(&e));
            largest = largest.max(max_abs(filt.tau_f()));
        }
        // New torque, held for h.
        let g = gravity_torques(model, &mut data, &q).unwrap().to_vec();
        for j in 0..n {
            let (qr, qdr) = reference(t, j);
            tau[j] = g[j] - 40.0 * (q[j] - qr) - 8.0 * (qd[j] - qdr);
        }
        for _ in 0..sub {
            let k1v = accel(&mut data, &q, &qd, &tau, &mut fr);
            let q2: Vec<f64> = (0..n).map(|j| q[j] + 0.5 * dt * qd[j]).collect();
            let v2: Vec<f64> = (0..n).map(|j| qd[j] + 0.5 * dt * k1v[j]).collect();
            let k2v = accel(&mut data, &q2, &v2, &tau, &mut fr);
            let q3: Vec<f64> = (0..n).map(|j| q[j] + 0.5 * dt * v2[j]).collect();
            let v3: Vec<f64> = (0..n).map(|j| qd[j] + 0.5 * dt * k2v[j]).collect();
            let k3v = accel(&mut data, &q3, &v3, &tau, &mut fr);
            let q4: Vec<f64> = (0..n).map(|j| q[j] + dt * v3[j]).collect();
            let v4: Vec<f64> = (0..n).map(|j| qd[j] + dt * k3v[j]).collect();
            let k4v = accel(&mut data, &q4, &v4, &tau, &mut fr);
            for j in 0..n {
                q[j] += dt / 6.0 * (qd[j] + 2.0 * v2[j] + 2.0 * v3[j] + v4[j]);
                qd[j] += dt / 6.0 * (k1v[j] + 2.0 * k2v[j] + 2.0 * k3v[j] + k4v[j]);
            }
        }
    }
    assert!(largest > 1.0, "the filtered torque is not trivial: {largest}");
    worst / largest
}

#[test]
fn filtered_regressor_predicts_the_filtered_torque_to_second_order_in_the_step() {
    let mut model = wam();
    let mut r = rng(11);
    randomize_joint_params(&mut model, &mut r);
    let hs = [4e-3, 2e-3, 1e-3];
    let res: Vec<f64> = hs.iter().map(|&h| closed_loop_residual(&model, h, 20.0)).collect();
    // O(h^2): halving the step divides the residual by about 4.
    for w in res.windows(2) {
        let ratio = w[0] / w[1];
        assert!((3.0..5.5).contains(&ratio), "residuals {res:?}: ratio {ratio}");
    }
    // About 1.3e-4 of the largest filtered torque at 1 kHz (friction reversals included).
    assert!(res[2] < 3e-4, "residuals {res:?}");
}

#[test]
fn filter_settings_and_lengths_are_checked() {
    let model = wam();
    let mut data = Data::new(&model);
    assert!(FilteredRegressor::new(&model, 0.0, 1e-3, None).is_err());
    assert!(FilteredRegressor::new(&model, 10.0, f64::NAN, None).is_err());
    assert!(FilteredRegressor::new(&model, 10.0, 1e-3, Some(SignFunction::Tanh { velocity_scale: -1.0 })).is_err());
    let mut f = FilteredRegressor::new(&model, 10.0, 1e-3, None).unwrap();
    assert!(matches!(
        f.update(&model, &mut data, &[0.0; 6], &[0.0; 7], &[0.0; 7]),
        Err(DynamicsError::Dimension { what: "q", .. })
    ));
    assert!(matches!(
        f.update(&model, &mut data, &[0.0; 7], &[0.0; 7], &[0.0; 3]),
        Err(DynamicsError::Dimension { what: "tau_held", .. })
    ));
    assert_eq!(f.samples(), 0);
    f.update(&model, &mut data, &[0.1; 7], &[0.2; 7], &[1.0; 7]).unwrap();
    // The first sample only starts the filters.
    assert_eq!(f.w().norm(), 0.0);
    assert_eq!(f.tau_f(), &[0.0; 7]);
    let mut e = vec![0.0; 7];
    assert!(f.prediction_error(&[0.0; 3], &mut e).is_err());
}
