//! The batched Slotine-Li torque and adaptation signal against the scalar
//! `slotine_li_with_adjoint`: every lane within rounding of it, and
//! bit-identical whatever the batch width, the lane and the other lanes
//! hold; the single-lane wrapper gives the same bits as a lane of a batch.

mod common;

use common::*;
use nac_multibody::batch::{BatchModel, Lane, SingleLaneSlotineLi, SlotineLiBatch};
use nac_multibody::{DynamicsError, Model, slotine_li_with_adjoint};
use rand_chacha::ChaCha8Rng;

/// One trial: its parameters and `(q, qd, v, a, r)`.
type Trial = (Model, [Vec<f64>; 5]);

fn random_trials(base: &Model, rng: &mut ChaCha8Rng, count: usize) -> Vec<Trial> {
    let n = base.nv();
    (0..count)
        .map(|_| {
            let mut m = base.clone();
            randomize_params(&mut m, rng);
            randomize_joint_params(&mut m, rng);
            let inputs = [
                uniform_vec(rng, n, 3.0),
                uniform_vec(rng, n, 4.0),
                uniform_vec(rng, n, 4.0),
                uniform_vec(rng, n, 20.0),
                uniform_vec(rng, n, 1.0),
            ];
            (m, inputs)
        })
        .collect()
}

/// `(tau, b)` of `trials[order[l]]` computed in lane `l` of a batch of `K`
/// (lanes past `order` repeat its last trial), returned in trial order.
fn batched<const K: usize>(trials: &[Trial], order: &[usize]) -> Vec<(Vec<f64>, Vec<f64>)> {
    let n = trials[0].0.nv();
    let batch = BatchModel::<K>::new(std::slice::from_ref(&trials[0].0)).unwrap();
    let mut work = SlotineLiBatch::new(&batch);
    let trial_of = |l: usize| order[l.min(order.len() - 1)];
    for l in 0..K {
        work.set_lane(l, &trials[trial_of(l)].0);
    }
    let lanes = |k: usize| -> Vec<Lane<K>> {
        (0..n).map(|i| Lane(std::array::from_fn(|l| trials[trial_of(l)].1[k][i]))).collect()
    };
    let (q, qd, v, a, r) = (lanes(0), lanes(1), lanes(2), lanes(3), lanes(4));
    work.compute(&batch, &q, &qd, &v, &a, &r).unwrap();
    let mut out = vec![(Vec::new(), Vec::new()); trials.len()];
    for (l, &t) in order.iter().enumerate() {
        let tau = work.tau().iter().map(|x| x.0[l]).collect();
        let b = (0..10 * n).map(|j| work.b(j / 10)[j % 10].0[l]).collect();
        out[t] = (tau, b);
    }
    out
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn check(base: &Model, rng: &mut ChaCha8Rng) {
    let trials = random_trials(base, rng, 8);
    let n = base.nv();
    let reference = batched::<8>(&trials, &[0, 1, 2, 3, 4, 5, 6, 7]);
    // Against the scalar algorithm, relative to the largest entry of each output.
    for (t, (m, x)) in trials.iter().enumerate() {
        let mut d = data(m);
        let mut b = vec![0.0; 10 * n];
        let tau = slotine_li_with_adjoint(m, &mut d, &x[0], &x[1], &x[2], &x[3], &x[4], &mut b).unwrap().to_vec();
        for (ours, theirs, what) in [(&reference[t].0, &tau, "tau"), (&reference[t].1, &b, "b")] {
            let scale = theirs.iter().fold(1.0_f64, |s, x| s.max(x.abs()));
            let worst = ours.iter().zip(theirs).fold(0.0_f64, |w, (a, e)| w.max((a - e).abs() / scale));
            assert!(worst < 1e-12, "{} trial {t}: {what} differs from the scalar one by {worst:e}", base.name());
        }
    }
    let same = |other: &[(Vec<f64>, Vec<f64>)], t: usize, what: &str| {
        assert_eq!(bits(&other[t].0), bits(&reference[t].0), "{} trial {t}: tau, {what}", base.name());
        assert_eq!(bits(&other[t].1), bits(&reference[t].1), "{} trial {t}: b, {what}", base.name());
    };
    let reversed = batched::<8>(&trials, &[7, 6, 5, 4, 3, 2, 1, 0]);
    let fours: Vec<_> = [[2, 0, 3, 1], [6, 4, 7, 5]].iter().map(|o| batched::<4>(&trials, o)).collect();
    for t in 0..8 {
        same(&reversed, t, "K = 8, lanes reversed");
        same(&batched::<1>(&trials, &[t]), t, "K = 1");
        same(&batched::<2>(&trials, &[t, 7 - t]), t, "K = 2");
        same(&fours[t / 4], t, "K = 4, shuffled");
        same(&batched::<16>(&trials, &[t]), t, "K = 16");
        // The one-lane wrapper the controller uses.
        let mut single = SingleLaneSlotineLi::new(&trials[t].0).unwrap();
        assert!(single.fits(&trials[t].0));
        let x = &trials[t].1;
        let mut b = vec![0.0; 10 * n];
        let tau = single.compute(&trials[t].0, &x[0], &x[1], &x[2], &x[3], &x[4], &mut b).unwrap().to_vec();
        assert_eq!(bits(&tau), bits(&reference[t].0), "{} trial {t}: tau, single lane", base.name());
        assert_eq!(bits(&b), bits(&reference[t].1), "{} trial {t}: b, single lane", base.name());
    }
}

#[test]
fn every_lane_agrees_with_the_scalar_slotine_li_and_no_lane_depends_on_the_batch() {
    let mut r = rng(777);
    for (_, model) in test_models() {
        check(&model, &mut r);
    }
    // The general-axis, prismatic and branched paths.
    for seed in 0..4 {
        check(&branched(seed), &mut r);
    }
}

#[test]
fn wrong_lengths_are_typed_errors() {
    let (_, model) = test_models().into_iter().next().unwrap();
    let n = model.nv();
    let mut single = SingleLaneSlotineLi::new(&model).unwrap();
    let ok = vec![0.0; n];
    let mut b = vec![0.0; 10 * n];
    let e = single.compute(&model, &ok, &ok, &ok, &ok[..n - 1], &ok, &mut b).unwrap_err();
    assert!(matches!(e, DynamicsError::Dimension { what: "a", .. }), "{e}");
    let mut short = vec![0.0; 10 * n - 1];
    assert!(single.compute(&model, &ok, &ok, &ok, &ok, &ok, &mut short).is_err());
    let batch = BatchModel::<4>::new(std::slice::from_ref(&model)).unwrap();
    let mut work = SlotineLiBatch::new(&batch);
    let lanes = vec![Lane::<4>::splat(0.0); n];
    assert!(work.compute(&batch, &lanes, &lanes, &lanes, &lanes, &lanes[1..]).is_err());
}
