//! The batched articulated-body algorithm against the scalar one: every
//! lane within rounding of it, and bit-identical whatever the batch width
//! and the other lanes.

mod common;

use common::*;
use nac_multibody::batch::{BatchData, BatchError, BatchModel, Lane, aba_batch};
use nac_multibody::{DynamicsError, Model, aba};
use rand_chacha::ChaCha8Rng;

/// Random trials of `base`'s structure (own inertias and armatures),
/// random states and torques.
fn random_trials(base: &Model, rng: &mut ChaCha8Rng, count: usize) -> (Vec<Model>, Vec<[Vec<f64>; 3]>) {
    let n = base.nv();
    let models = (0..count)
        .map(|_| {
            let mut m = base.clone();
            randomize_params(&mut m, rng);
            randomize_joint_params(&mut m, rng);
            m
        })
        .collect();
    let inputs =
        (0..count).map(|_| [uniform_vec(rng, n, 3.0), uniform_vec(rng, n, 4.0), uniform_vec(rng, n, 20.0)]).collect();
    (models, inputs)
}

/// The batched accelerations of `trials[order[l]]` in lane `l` (a batch of
/// `K`), returned in trial order.
fn batched<const K: usize>(models: &[Model], inputs: &[[Vec<f64>; 3]], order: &[usize]) -> Vec<Vec<f64>> {
    let n = models[0].nv();
    let lane_models: Vec<Model> = order.iter().map(|&t| models[t].clone()).collect();
    let batch = BatchModel::<K>::new(&lane_models).unwrap();
    let mut bd = BatchData::new(&batch);
    let lanes = |k: usize| -> Vec<Lane<K>> {
        (0..n).map(|i| Lane(std::array::from_fn(|l| inputs[order[l.min(order.len() - 1)]][k][i]))).collect()
    };
    let (q, qd, tau) = (lanes(0), lanes(1), lanes(2));
    let (qdd, failed) = aba_batch(&batch, &mut bd, &q, &qd, &tau).unwrap();
    let qdd = qdd.to_vec();
    assert!(failed.is_empty());
    let mut out = vec![Vec::new(); models.len()];
    for (l, &t) in order.iter().enumerate() {
        out[t] = (0..n).map(|i| qdd[i].0[l]).collect();
        assert!(bd.lane_error(l).is_none());
    }
    out
}

/// Every trial's accelerations agree with the scalar ABA's to rounding
/// (relative to the largest acceleration of the trial: the two differ in
/// the order of their operations, fused multiply-adds and the sine), and
/// are the same bits in a batch of 1, 2, 3, 4 or 8 lanes, in any lane, next
/// to any other trials.
fn check(base: &Model, rng: &mut ChaCha8Rng) {
    let (models, inputs) = random_trials(base, rng, 8);
    let reference = batched::<8>(&models, &inputs, &[0, 1, 2, 3, 4, 5, 6, 7]);
    let mut worst = 0.0_f64;
    for (t, m) in models.iter().enumerate() {
        let mut d = data(m);
        let expected = aba(m, &mut d, &inputs[t][0], &inputs[t][1], &inputs[t][2]).unwrap();
        let scale = expected.iter().fold(1.0_f64, |s, x| s.max(x.abs()));
        for (x, e) in reference[t].iter().zip(expected) {
            worst = worst.max((x - e).abs() / scale);
        }
    }
    assert!(worst < 1e-12, "{}: batched against scalar ABA, relative difference {worst:e}", base.name());
    let same = |other: Vec<Vec<f64>>, what: &str| {
        for (t, (a, b)) in other.iter().zip(&reference).enumerate() {
            let bits = |v: &Vec<f64>| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(a), bits(b), "{} trial {t}: {what}", base.name());
        }
    };
    same(batched::<8>(&models, &inputs, &[7, 6, 5, 4, 3, 2, 1, 0]), "K=8, lanes reversed");
    for t in 0..8 {
        let mut one = reference.clone();
        one[t] = batched::<1>(&models, &inputs, &[t])[t].clone();
        same(one, "K=1");
    }
    let mut by_pairs = vec![Vec::new(); 8];
    let mut by_fours = vec![Vec::new(); 8];
    for p in 0..4 {
        let out = batched::<2>(&models, &inputs, &[2 * p + 1, 2 * p]);
        by_pairs[2 * p + 1] = out[2 * p + 1].clone();
        by_pairs[2 * p] = out[2 * p].clone();
    }
    for f in 0..2 {
        let order = [4 * f + 2, 4 * f, 4 * f + 3, 4 * f + 1];
        let out = batched::<4>(&models, &inputs, &order);
        for t in order {
            by_fours[t] = out[t].clone();
        }
    }
    same(by_pairs, "K=2");
    same(by_fours, "K=4, shuffled");
    let three = batched::<3>(&models, &inputs, &[5, 0, 3]);
    for t in [5, 0, 3] {
        assert_eq!(
            three[t].iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            reference[t].iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        );
    }
}

#[test]
fn every_lane_agrees_with_the_scalar_aba_and_no_lane_depends_on_the_batch() {
    let mut r = rng(4242);
    for (_, model) in test_models() {
        check(&model, &mut r);
        check(&model, &mut r);
    }
    // The general-axis, prismatic and branched paths, several trees.
    for seed in 0..4 {
        check(&branched(seed), &mut r);
    }
}

#[test]
fn an_inconsistent_lane_fails_alone_with_the_scalar_error() {
    let robot = wam();
    let n = robot.nv();
    let mut bad = robot.clone();
    // A negative mass and inertia on the last link: its articulated inertia
    // is not positive.
    let mut phi = *robot.link_params(n - 1);
    phi *= -1.0;
    bad.set_link_params(n - 1, &phi);
    let models = [robot.clone(), bad.clone(), robot.clone(), robot.clone()];
    let batch = BatchModel::<4>::new(&models).unwrap();
    let mut bd = BatchData::new(&batch);
    let q = vec![Lane([0.1, 0.2, 0.3, 0.4]); n];
    let qd = vec![Lane([0.5, -0.5, 0.25, 1.0]); n];
    let mut tau = vec![Lane([1.0, 2.0, 3.0, 4.0]); n];
    // A non-finite torque on lane 3 poisons that lane only.
    tau[2].0[3] = f64::NAN;
    let (qdd, failed) = aba_batch(&batch, &mut bd, &q, &qd, &tau).unwrap();
    let qdd = qdd.to_vec();
    assert!(failed.contains(1) && !failed.contains(0) && !failed.contains(2) && !failed.contains(3));
    let mut d = data(&bad);
    let scalar_err = aba(&bad, &mut d, &[0.2; 7], &[-0.5; 7], &[2.0; 7]).unwrap_err();
    // The same joint and, to rounding, the same value of D.
    let (
        DynamicsError::SingularArticulatedInertia { index: i_s, value: v_s },
        Some(DynamicsError::SingularArticulatedInertia { index: i_b, value: v_b }),
    ) = (&scalar_err, bd.lane_error(1))
    else {
        panic!("{scalar_err:?} against {:?}", bd.lane_error(1));
    };
    assert_eq!((*i_s, i_b), (6, 6));
    assert!((v_s - v_b).abs() <= 1e-12 * v_s.abs(), "{v_s} vs {v_b}");
    for (l, &(qv, qdv, tv)) in [(0.1, 0.5, 1.0), (0.0, 0.0, 0.0), (0.3, 0.25, 3.0)].iter().enumerate() {
        if l == 1 {
            continue;
        }
        let mut d = data(&robot);
        let expected = aba(&robot, &mut d, &[qv; 7], &[qdv; 7], &[tv; 7]).unwrap();
        assert!((0..n).all(|i| (qdd[i].0[l] - expected[i]).abs() <= 1e-12 * (1.0 + expected[i].abs())), "lane {l}");
    }
    assert!(qdd.iter().any(|x| x.0[3].is_nan()));
}

#[test]
fn a_model_always_fits_a_batch_with_itself() {
    // Structure is compared bit for bit: NaN gravity (which `!=` never
    // finds equal to itself) does not stop a model from batching with
    // itself, and the plant built on it does not panic.
    let mut odd = wam();
    odd.set_gravity(nac_spatial::Vec3::new(0.0, f64::NAN, -9.81));
    let mut batch = BatchModel::<2>::new(&[odd.clone(), odd.clone()]).unwrap();
    batch.set_lane(1, &odd).unwrap();
    let mut bd = BatchData::new(&batch);
    let zero = vec![Lane::splat(0.0); odd.nv()];
    let (qdd, _) = aba_batch(&batch, &mut bd, &zero, &zero, &zero).unwrap();
    assert!(qdd.iter().any(|x| x.0[0].is_nan()));
    // A different NaN payload is another gravity.
    let mut other = odd.clone();
    other.set_gravity(nac_spatial::Vec3::new(0.0, -f64::NAN, -9.81));
    assert!(batch.set_lane(0, &other).is_err());
}

#[test]
fn models_of_another_structure_are_refused() {
    let wam = wam();
    let other = branched(1);
    let err = BatchModel::<2>::new(&[wam.clone(), other]).unwrap_err();
    assert!(matches!(err, BatchError::StructureMismatch { .. }), "{err}");
    assert!(matches!(BatchModel::<2>::new(&[]), Err(BatchError::Empty)));
    assert!(matches!(
        BatchModel::<1>::new(&[wam.clone(), wam.clone()]),
        Err(BatchError::TooManyLanes { got: 2, lanes: 1 })
    ));
    let mut moved = wam.clone();
    moved.set_gravity(nac_spatial::Vec3::zeros());
    let mut batch = BatchModel::<2>::new(std::slice::from_ref(&wam)).unwrap();
    assert!(batch.set_lane(1, &moved).unwrap_err().to_string().contains("gravity"));
    assert!(matches!(batch.set_lane(2, &wam), Err(BatchError::NoSuchLane { lane: 2, lanes: 2 })));
    let mut bd = BatchData::new(&batch);
    let short = vec![Lane::splat(0.0); 3];
    let full = vec![Lane::splat(0.0); wam.nv()];
    assert!(matches!(aba_batch(&batch, &mut bd, &short, &full, &full), Err(DynamicsError::Dimension { .. })));
}
