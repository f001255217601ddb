//! The identities of rigid-body dynamics, on seeded random states and random
//! consistent parameters, for the WAM, a branched tree with prismatic joints,
//! and the planar arm; every identity also with non-zero joint armature (and
//! friction, which the rigid-body algorithms must ignore).

mod common;

use common::*;
use nac_multibody::*;
use nalgebra::{DMatrix, DVector};

const TRIALS: usize = 40;

/// Runs `f(model, data, state)` on every test model with random states: in
/// turn with its own parameters, random link parameters, random link and
/// joint parameters (armature and friction), and its own link parameters with
/// random joint parameters.
fn check(mut f: impl FnMut(&str, &Model, &mut Data, &[Vec<f64>; 4])) {
    for (name, original) in test_models() {
        let mut r = rng(0xD1CE);
        let mut model = original.clone();
        for trial in 0..TRIALS {
            match trial % 4 {
                0 => model = original.clone(),
                1 => randomize_params(&mut model, &mut r),
                2 => randomize_joint_params(&mut model, &mut r),
                _ => {
                    model = original.clone();
                    randomize_joint_params(&mut model, &mut r);
                }
            }
            let n = model.nv();
            let state = [
                uniform_vec(&mut r, n, 3.0),
                uniform_vec(&mut r, n, 2.0),
                uniform_vec(&mut r, n, 2.0),
                uniform_vec(&mut r, n, 2.0),
            ];
            let mut data = Data::new(&model);
            f(name, &model, &mut data, &state);
        }
    }
}

fn phi(model: &Model) -> DVector<f64> {
    DVector::from_vec(model.params())
}

/// `diag(Ia) x`: the armature part of `M(q) x`, which the link regressor
/// does not cover.
fn armature_times(model: &Model, x: &[f64]) -> DVector<f64> {
    DVector::from_fn(model.nv(), |j, _| model.armature(j) * x[j])
}

/// Tolerance scaled by the size of the compared values.
fn tol(scale: f64) -> f64 {
    1e-10 * (1.0 + scale)
}

#[test]
fn slotine_li_regressor_times_phi_is_slotine_li_dynamics() {
    // [Y  Y_J] [Phi; Psi] = M a + C v + g + Fv qd + Fc s(qd), M including diag(Ia).
    for sign in [SignFunction::Discontinuous, SignFunction::Tanh { velocity_scale: 0.3 }] {
        check(|name, model, data, [q, qd, v, a]| {
            let y = slotine_li_regressor(model, data, q, qd, v, a).unwrap().clone();
            let yj = joint_regressor(model, data, qd, a, sign).unwrap().clone();
            let mut tau = slotine_li(model, data, q, qd, v, a).unwrap().to_vec();
            let mut tau_f = vec![0.0; model.nv()];
            friction_torques(model, qd, sign, &mut tau_f).unwrap();
            for (t, f) in tau.iter_mut().zip(&tau_f) {
                *t += f;
            }
            let ypsi = &y * phi(model) + &yj * DVector::from_vec(model.joint_param_vector());
            assert!(max_diff(ypsi.as_slice(), &tau) < tol(max_abs(&tau)), "{name}: {ypsi} vs {tau:?}");
        });
    }
}

#[test]
fn joint_regressor_and_friction_follow_their_formulas() {
    check(|name, model, data, [_, qd, _, a]| {
        let n = model.nv();
        let sign = SignFunction::Tanh { velocity_scale: 0.5 };
        let yj = joint_regressor(model, data, qd, a, sign).unwrap().clone();
        let mut tau_f = vec![0.0; n];
        friction_torques(model, qd, SignFunction::Discontinuous, &mut tau_f).unwrap();
        for j in 0..n {
            for c in 0..3 * n {
                let expected = match c.checked_sub(3 * j) {
                    Some(0) => a[j],
                    Some(1) => qd[j],
                    Some(2) => (qd[j] / 0.5).tanh(),
                    _ => 0.0,
                };
                assert_eq!(yj[(j, c)], expected, "{name}: row {j} column {c}");
            }
            let p = model.joint_params(j);
            let want = p.viscous * qd[j] + p.coulomb * qd[j].signum();
            assert!((tau_f[j] - want).abs() <= 1e-14 * (1.0 + want.abs()), "{name}: joint {j}");
        }
    });
}

#[test]
fn gravity_from_subtree_weights_is_rnea_at_rest() {
    // g(q) = RNEA(q, 0, 0) (whatever the armature and friction, which act
    // only with motion), also with gravity along a random direction.
    let mut r = rng(0x6A);
    check(|name, model, data, [q, _, _, _]| {
        let n = model.nv();
        let zero = vec![0.0; n];
        let mut tilted = model.clone();
        tilted.set_gravity(vec3(&mut r, 12.0));
        for m in [model, &tilted] {
            let want = rnea(m, data, q, &zero, &zero).unwrap().to_vec();
            let got = gravity_torques(m, data, q).unwrap().to_vec();
            assert!(max_diff(&got, &want) < 1e-12 * (1.0 + max_abs(&want)), "{name}: {got:?} vs {want:?}");
        }
        // And it is linear in gravity: zero gravity, zero torque.
        let mut free = model.clone();
        free.set_gravity(nac_spatial::Vec3::zeros());
        assert!(gravity_torques(&free, data, q).unwrap().iter().all(|&t| t == 0.0), "{name}");
    });
}

#[test]
fn armature_adds_a_diagonal_to_the_mass_matrix_and_nothing_else() {
    // M(q; Ia) = M(q; 0) + diag(Ia), RNEA(q, qd, qdd; Ia) = RNEA(...; 0) + Ia qdd,
    // and the Coriolis matrix does not change.
    check(|name, model, data, [q, qd, qdd, _]| {
        let mut bare = model.clone();
        clear_joint_params(&mut bare);
        let mut bd = Data::new(&bare);
        let m = crba(model, data, q).unwrap().clone();
        let m0 = crba(&bare, &mut bd, q).unwrap().clone();
        let tau = rnea(model, data, q, qd, qdd).unwrap().to_vec();
        let tau0 = rnea(&bare, &mut bd, q, qd, qdd).unwrap().to_vec();
        let c = coriolis_matrix(model, data, q, qd).unwrap().clone();
        let c0 = coriolis_matrix(&bare, &mut bd, q, qd).unwrap().clone();
        for j in 0..model.nv() {
            let ia = model.armature(j);
            for k in 0..model.nv() {
                let want = m0[(j, k)] + if j == k { ia } else { 0.0 };
                assert!((m[(j, k)] - want).abs() < tol(want.abs()), "{name}: M[{j},{k}]");
            }
            assert!((tau[j] - tau0[j] - ia * qdd[j]).abs() < tol(tau[j].abs()), "{name}: tau[{j}]");
        }
        assert_eq!(c, c0, "{name}: the Coriolis matrix ignores armature");
    });
}

#[test]
fn ordinary_regressor_times_phi_is_rnea() {
    check(|name, model, data, [q, qd, qdd, _]| {
        let y = regressor(model, data, q, qd, qdd).unwrap().clone();
        let tau = rnea(model, data, q, qd, qdd).unwrap().to_vec();
        let yphi = &y * phi(model) + armature_times(model, qdd);
        assert!(max_diff(yphi.as_slice(), &tau) < tol(max_abs(&tau)), "{name}");
        // And Slotine-Li with v = qd, a = qdd is RNEA.
        let sl = slotine_li(model, data, q, qd, qd, qdd).unwrap().to_vec();
        assert!(max_diff(&sl, &tau) < tol(max_abs(&tau)), "{name}");
    });
}

#[test]
fn regressor_obeys_polarisation_identity() {
    // Y_SL(q, qd, a, v) = Y(q, (qd+v)/2, a) - Y(q, (qd-v)/2, 0) + Y(q, 0, 0)
    check(|name, model, data, [q, qd, v, a]| {
        let n = model.nv();
        let plus: Vec<f64> = qd.iter().zip(v).map(|(x, y)| 0.5 * (x + y)).collect();
        let minus: Vec<f64> = qd.iter().zip(v).map(|(x, y)| 0.5 * (x - y)).collect();
        let zero = vec![0.0; n];
        let ysl = slotine_li_regressor(model, data, q, qd, v, a).unwrap().clone();
        let y1 = regressor(model, data, q, &plus, a).unwrap().clone();
        let y2 = regressor(model, data, q, &minus, &zero).unwrap().clone();
        let y3 = regressor(model, data, q, &zero, &zero).unwrap().clone();
        let diff = (&ysl - (y1 - y2 + y3)).abs().max();
        assert!(diff < tol(ysl.abs().max()), "{name}: {diff}");
    });
}

#[test]
fn regressor_is_zero_outside_supporting_joints() {
    check(|name, model, data, [q, qd, v, a]| {
        let y = slotine_li_regressor(model, data, q, qd, v, a).unwrap();
        for j in 0..model.nv() {
            for i in 0..model.nv() {
                if !model.supports(j, i) {
                    for k in 0..10 {
                        assert_eq!(y[(j, 10 * i + k)], 0.0, "{name}: row {j} block {i}");
                    }
                }
            }
        }
    });
}

#[test]
fn crba_columns_are_rnea_of_unit_accelerations() {
    check(|name, model, data, [q, _, _, _]| {
        let n = model.nv();
        let m = crba(model, data, q).unwrap().clone();
        let zero = vec![0.0; n];
        let g = rnea(model, data, q, &zero, &zero).unwrap().to_vec();
        for k in 0..n {
            let mut e = vec![0.0; n];
            e[k] = 1.0;
            let col: Vec<f64> = rnea(model, data, q, &zero, &e).unwrap().iter().zip(&g).map(|(t, g)| t - g).collect();
            assert!(max_diff(m.column(k).as_slice(), &col) < tol(max_abs(&col)), "{name}: column {k}");
        }
        assert_eq!(m, m.transpose(), "{name}: M symmetric");
        assert!(m.clone().cholesky().is_some(), "{name}: M positive-definite");
    });
}

#[test]
fn aba_inverts_rnea_and_agrees_with_crba_cholesky() {
    check(|name, model, data, [q, qd, qdd, _]| {
        let tau = rnea(model, data, q, qd, qdd).unwrap().to_vec();
        let back = aba(model, data, q, qd, &tau).unwrap().to_vec();
        assert!(max_diff(&back, qdd) < 1e-8 * (1.0 + max_abs(qdd)), "{name}: {back:?} vs {qdd:?}");
        let back2 = forward_dynamics_crba(model, data, q, qd, &tau).unwrap().to_vec();
        assert!(max_diff(&back2, qdd) < 1e-8 * (1.0 + max_abs(qdd)), "{name}");
    });
}

#[test]
fn coriolis_matrix_reproduces_velocity_terms() {
    check(|name, model, data, [q, qd, v, a]| {
        let n = model.nv();
        let zero = vec![0.0; n];
        let c = coriolis_matrix(model, data, q, qd).unwrap().clone();
        let g = gravity_torques(model, data, q).unwrap().to_vec();
        // C qd + g = RNEA(q, qd, 0)
        let nle = nonlinear_effects(model, data, q, qd).unwrap().to_vec();
        let cqd = &c * DVector::from_column_slice(qd);
        let lhs: Vec<f64> = cqd.iter().zip(&g).map(|(x, y)| x + y).collect();
        assert!(max_diff(&lhs, &nle) < tol(max_abs(&nle)), "{name}");
        // M a + C v + g = Slotine-Li(q, qd, v, a)
        let m = crba(model, data, q).unwrap().clone();
        let sl = slotine_li(model, data, q, qd, v, a).unwrap().to_vec();
        let lhs = &m * DVector::from_column_slice(a) + &c * DVector::from_column_slice(v) + DVector::from_vec(g);
        assert!(max_diff(lhs.as_slice(), &sl) < tol(max_abs(&sl)), "{name}");
        let _ = zero;
    });
}

#[test]
fn mdot_minus_2c_is_skew_symmetric() {
    check(|name, model, data, [q, qd, _, _]| {
        // Mdot along qd by central differences.
        let h = 1e-6;
        let qp: Vec<f64> = q.iter().zip(qd).map(|(x, v)| x + h * v).collect();
        let qm: Vec<f64> = q.iter().zip(qd).map(|(x, v)| x - h * v).collect();
        let mp = crba(model, data, &qp).unwrap().clone();
        let mm = crba(model, data, &qm).unwrap().clone();
        let mdot = (mp - mm) / (2.0 * h);
        let c = coriolis_matrix(model, data, q, qd).unwrap().clone();
        let n_mat: DMatrix<f64> = &mdot - &c * 2.0;
        let asym = (&n_mat + n_mat.transpose()).abs().max();
        assert!(asym < 1e-6 * (1.0 + mdot.abs().max()), "{name}: |N + N^T| = {asym}");
        // And the Christoffel property Mdot = C + C^T.
        assert!((&mdot - (&c + c.transpose())).abs().max() < 1e-6 * (1.0 + mdot.abs().max()), "{name}");
    });
}

#[test]
fn adjoint_pass_is_regressor_transpose_times_r() {
    check(|name, model, data, [q, qd, v, a]| {
        let n = model.nv();
        let r: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7 + q[0]).sin()).collect();
        let y = slotine_li_regressor(model, data, q, qd, v, a).unwrap().clone();
        let tau_y = (&y * phi(model) + armature_times(model, a)).as_slice().to_vec();
        let mut b = vec![0.0; 10 * n];
        let tau = slotine_li_with_adjoint(model, data, q, qd, v, a, &r, &mut b).unwrap().to_vec();
        let expected = y.transpose() * DVector::from_column_slice(&r);
        assert!(max_diff(&b, expected.as_slice()) < tol(max_abs(expected.as_slice())), "{name}");
        assert!(max_diff(&tau, &tau_y) < tol(max_abs(&tau)), "{name}");
    });
}

#[test]
fn kinetic_energy_is_half_qd_m_qd_and_jacobians_give_velocities() {
    check(|name, model, data, [q, qd, _, _]| {
        let m = crba(model, data, q).unwrap().clone();
        let qdv = DVector::from_column_slice(qd);
        let ke = kinetic_energy(model, data, q, qd).unwrap();
        let expected = 0.5 * qdv.dot(&(&m * &qdv));
        assert!((ke - expected).abs() < tol(expected), "{name}");
        // World Jacobian of the last body times qd equals its velocity (world coordinates).
        let last = model.nv() - 1;
        let frame = Frame { name: "last".into(), body: Some(last), placement: nac_spatial::Se3::identity() };
        let v_local = *data.body_velocity(last);
        let pose = *data.body_pose(last);
        let jw = frame_jacobian(model, data, q, &frame, ReferenceFrame::World).unwrap().clone();
        let vw = pose.act_motion(&v_local).to_vector();
        assert!((&jw * &qdv - vw).norm() < tol(vw.norm()), "{name}: world jacobian");
        let jl = frame_jacobian(model, data, q, &frame, ReferenceFrame::Local).unwrap().clone();
        assert!((&jl * &qdv - v_local.to_vector()).norm() < tol(vw.norm()), "{name}: local jacobian");
    });
}

#[test]
fn frame_jacobian_matches_finite_differences_of_the_pose() {
    check(|name, model, data, [q, qd, _, _]| {
        let Some(frame) = model.frames().last().cloned() else { return };
        if frame.body.is_none() {
            return;
        }
        let h = 1e-6;
        let qp: Vec<f64> = q.iter().zip(qd).map(|(x, v)| x + h * v).collect();
        let qm: Vec<f64> = q.iter().zip(qd).map(|(x, v)| x - h * v).collect();
        forward_kinematics(model, data, &qp).unwrap();
        let pp = frame_pose(data, &frame);
        forward_kinematics(model, data, &qm).unwrap();
        let pm = frame_pose(data, &frame);
        // Body twist from the relative pose, in the frame's coordinates.
        let twist = (pm.inverse() * pp).log() * (1.0 / (2.0 * h));
        let jl = frame_jacobian(model, data, q, &frame, ReferenceFrame::Local).unwrap().clone();
        let v = &jl * DVector::from_column_slice(qd);
        assert!((v - twist.to_vector()).norm() < 1e-5 * (1.0 + twist.coord_norm()), "{name}");
    });
}

#[test]
fn energy_is_conserved_in_free_motion() {
    // No gravity, no torque: integrate ABA with RK4 and watch the kinetic
    // energy, without and with armature (friction is not part of ABA).
    let mut r = rng(5);
    let with_armature = test_models().into_iter().map(|(name, mut m)| {
        randomize_joint_params(&mut m, &mut r);
        (name, m)
    });
    for (name, mut model) in test_models().into_iter().chain(with_armature.collect::<Vec<_>>()) {
        model.set_gravity(nac_spatial::Vec3::zeros());
        let n = model.nv();
        let mut r = rng(99);
        let mut q = uniform_vec(&mut r, n, 1.0);
        let mut qd = uniform_vec(&mut r, n, 1.0);
        let mut data = Data::new(&model);
        let tau = vec![0.0; n];
        let e0 = kinetic_energy(&model, &mut data, &q, &qd).unwrap();
        let dt = 1e-3;
        let mut f = |q: &[f64], qd: &[f64]| aba(&model, &mut data, q, qd, &tau).unwrap().to_vec();
        for _ in 0..2000 {
            let add = |x: &[f64], k: &[f64], s: f64| -> Vec<f64> { x.iter().zip(k).map(|(a, b)| a + s * b).collect() };
            let k1v = f(&q, &qd);
            let k1q = qd.clone();
            let k2v = f(&add(&q, &k1q, dt / 2.0), &add(&qd, &k1v, dt / 2.0));
            let k2q = add(&qd, &k1v, dt / 2.0);
            let k3v = f(&add(&q, &k2q, dt / 2.0), &add(&qd, &k2v, dt / 2.0));
            let k3q = add(&qd, &k2v, dt / 2.0);
            let k4v = f(&add(&q, &k3q, dt), &add(&qd, &k3v, dt));
            let k4q = add(&qd, &k3v, dt);
            for i in 0..n {
                q[i] += dt / 6.0 * (k1q[i] + 2.0 * k2q[i] + 2.0 * k3q[i] + k4q[i]);
                qd[i] += dt / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i]);
            }
        }
        let mut data = Data::new(&model);
        let e1 = kinetic_energy(&model, &mut data, &q, &qd).unwrap();
        assert!((e1 - e0).abs() < 1e-7 * e0, "{name}: energy {e0} -> {e1}");
    }
}

#[test]
fn power_balance_with_gravity() {
    // d/dt (T + U) = qd . tau along the motion, checked by central differences.
    check(|name, model, data, [q, qd, qdd, _]| {
        let tau = rnea(model, data, q, qd, qdd).unwrap().to_vec();
        let h = 1e-5;
        let energy = |data: &mut Data, s: f64| {
            let qs: Vec<f64> = q.iter().zip(qd).zip(qdd).map(|((x, v), a)| x + s * v + 0.5 * s * s * a).collect();
            let vs: Vec<f64> = qd.iter().zip(qdd).map(|(v, a)| v + s * a).collect();
            kinetic_energy(model, data, &qs, &vs).unwrap() + potential_energy(model, data, &qs).unwrap()
        };
        let de = (energy(data, h) - energy(data, -h)) / (2.0 * h);
        let power: f64 = qd.iter().zip(&tau).map(|(v, t)| v * t).sum();
        assert!((de - power).abs() < 1e-5 * (1.0 + power.abs()), "{name}: {de} vs {power}");
    });
}

#[test]
fn wrong_lengths_are_reported() {
    let model = wam();
    let mut data = Data::new(&model);
    let err = rnea(&model, &mut data, &[0.0; 6], &[0.0; 7], &[0.0; 7]).unwrap_err();
    assert_eq!(err, DynamicsError::Dimension { what: "q", expected: 7, got: 6 });
    assert!(err.to_string().contains("`q` has length 6"));
    let err = aba(&model, &mut data, &[0.0; 7], &[0.0; 7], &[0.0; 8]).unwrap_err();
    assert!(err.to_string().contains("tau"));
    let mut m2 = model.clone();
    assert!(m2.set_params(&[0.0; 69]).is_err());
}

#[test]
fn a_workspace_made_for_another_model_is_refused() {
    // Data::new for the 6-joint UR5, used with the 7-joint WAM: every
    // algorithm says so instead of indexing past the workspace's buffers.
    let model = wam();
    let ur5 = Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/ur5.urdf")).unwrap();
    let mut data = Data::new(&ur5);
    let z = [0.1; 7];
    let mut x = [1.0; 7];
    let frame = model.frames().last().unwrap().clone();
    let sign = SignFunction::Tanh { velocity_scale: 0.01 };
    let expected = DynamicsError::Dimension { what: "workspace (Data)", expected: 7, got: 6 };
    let d = &mut data;
    let errors = [
        ("rnea", rnea(&model, d, &z, &z, &z).err()),
        ("nonlinear_effects", nonlinear_effects(&model, d, &z, &z).err()),
        ("aba", aba(&model, d, &z, &z, &z).err()),
        ("forward_dynamics_crba", forward_dynamics_crba(&model, d, &z, &z, &z).err()),
        ("crba", crba(&model, d, &z).err()),
        ("gravity_torques", gravity_torques(&model, d, &z).err()),
        ("coriolis_matrix", coriolis_matrix(&model, d, &z, &z).err()),
        ("kinetic_energy", kinetic_energy(&model, d, &z, &z).err()),
        ("potential_energy", potential_energy(&model, d, &z).err()),
        ("forward_kinematics", forward_kinematics(&model, d, &z).err()),
        ("frame_jacobian", frame_jacobian(&model, d, &z, &frame, ReferenceFrame::World).err()),
        ("mass_matrix_solve", mass_matrix_solve(&model, d, &z, &mut x).err()),
        ("regressor", regressor(&model, d, &z, &z, &z).err()),
        ("slotine_li_regressor", slotine_li_regressor(&model, d, &z, &z, &z, &z).err()),
        ("slotine_li", slotine_li(&model, d, &z, &z, &z, &z).err()),
        ("joint_regressor", joint_regressor(&model, d, &z, &z, sign).err()),
        ("momentum", MomentumRegressor::new(&model, None).unwrap().compute(&model, d, &z, &z).err()),
        ("filtered", FilteredRegressor::new(&model, 10.0, 1e-3, None).unwrap().update(&model, d, &z, &z, &z).err()),
    ];
    for (name, err) in errors {
        assert_eq!(err.as_ref(), Some(&expected), "{name}");
    }
    let mut b = vec![0.0; 70];
    let err = slotine_li_with_adjoint(&model, d, &z, &z, &z, &z, &z, &mut b).unwrap_err();
    assert_eq!(err, expected);
    assert!(err.to_string().contains("workspace (Data)` has length 6, the model needs 7"), "{err}");
}

#[test]
fn inconsistent_parameters_are_reported_by_forward_dynamics() {
    let mut model = wam();
    let mut bad = *model.link_params(6);
    bad[0] = -1.0; // negative mass of the last link
    for k in 4..7 {
        bad[k] = -1.0;
    }
    model.set_link_params(6, &bad);
    let mut data = Data::new(&model);
    let z = vec![0.0; 7];
    assert!(matches!(
        aba(&model, &mut data, &z, &z, &z),
        Err(DynamicsError::SingularArticulatedInertia { index: 6, .. })
    ));
    assert!(matches!(
        forward_dynamics_crba(&model, &mut data, &z, &z, &z),
        Err(DynamicsError::SingularMassMatrix { .. })
    ));
}
