//! Data for the identification tests: the WAM, exciting and poor
//! trajectories, noise.
#![allow(dead_code)]

use nac_identify::Samples;
use nac_multibody::{Data, Model, rnea};
use nac_spd::Vec10;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

pub(crate) fn wam() -> Model {
    Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/wam7.urdf")).unwrap()
}

pub(crate) fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// A sum of sines per joint: `q_j(t) = sum_k a_jk sin(w_k t + p_jk)` with
/// amplitude `amp`, frequencies `base * (1, 2.3, 3.7)` shifted per joint.
pub(crate) fn sines(n: usize, amp: f64, base: f64, phase: f64) -> impl Fn(f64, usize) -> (f64, f64, f64) {
    move |t, j| {
        let (mut q, mut qd, mut qdd) = (0.0, 0.0, 0.0);
        for (k, mult) in [1.0, 2.3, 3.7].iter().enumerate() {
            let w = base * mult * (1.0 + 0.11 * j as f64);
            let a = amp / (1.0 + k as f64);
            let p = phase + 0.7 * j as f64 + 1.3 * k as f64;
            q += a * (w * t + p).sin();
            qd += a * w * (w * t + p).cos();
            qdd -= a * w * w * (w * t + p).sin();
        }
        let _ = n;
        (q, qd, qdd)
    }
}

/// Samples of `traj` every `dt` for `count` samples, with the torques of
/// `truth` by RNEA (exact), plus Gaussian torque noise of std `noise`.
pub(crate) fn samples(
    truth: &Model,
    traj: impl Fn(f64, usize) -> (f64, f64, f64),
    dt: f64,
    count: usize,
    noise: f64,
    seed: u64,
) -> Samples {
    let n = truth.nv();
    let mut data = Data::new(truth);
    let mut r = rng(seed);
    let normal = Normal::new(0.0, 1.0).unwrap();
    let mut s = Samples { n, ..Samples::default() };
    let mut qdd_all = Vec::new();
    for k in 0..count {
        let t = k as f64 * dt;
        let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for j in 0..n {
            (q[j], qd[j], qdd[j]) = traj(t, j);
        }
        let tau = rnea(truth, &mut data, &q, &qd, &qdd).unwrap();
        s.t.push(t);
        s.q.extend(&q);
        s.qd.extend(&qd);
        qdd_all.extend(&qdd);
        s.tau.extend(tau.iter().map(|x| x + noise * normal.sample(&mut r)));
    }
    s.qdd = Some(qdd_all);
    s
}

/// Every link's parameters scaled by `1 + eps`, `eps` elementwise uniform in
/// `[-spread, spread]`, redrawn until consistent.
pub(crate) fn perturbed(truth: &Model, spread: f64, seed: u64) -> Vec<Vec10> {
    let mut r = rng(seed);
    let u = rand_distr::Uniform::new(-spread, spread).unwrap();
    (0..truth.nv())
        .map(|i| {
            loop {
                let phi = truth.link_params(i).map(|x| x * (1.0 + u.sample(&mut r)));
                if nac_spd::is_consistent(&phi) {
                    break phi;
                }
            }
        })
        .collect()
}

pub(crate) fn truth_params(truth: &Model) -> Vec<Vec10> {
    (0..truth.nv()).map(|i| *truth.link_params(i)).collect()
}

pub(crate) fn flat(p: &[Vec10]) -> Vec<f64> {
    p.iter().flat_map(|x| x.iter().copied()).collect()
}
