//! The batched articulated-body algorithm against the scalar one: every
//! lane bit-identical, whatever the batch width and the other lanes.

mod common;

use common::*;
use nac_multibody::batch::{BatchData, BatchError, BatchModel, Lane, aba_batch};
use nac_multibody::{DynamicsError, Model, aba};
use rand_chacha::ChaCha8Rng;

/// `K` random trials of `base`'s structure (own inertias and armatures per
/// lane), random states and torques; checks every lane's accelerations and
/// errors against the scalar ABA with `==`.
fn check<const K: usize>(base: &Model, rng: &mut ChaCha8Rng, rounds: usize) {
    let n = base.nv();
    for _ in 0..rounds {
        let models: Vec<Model> = (0..K)
            .map(|_| {
                let mut m = base.clone();
                randomize_params(&mut m, rng);
                randomize_joint_params(&mut m, rng);
                m
            })
            .collect();
        let batch = BatchModel::<K>::new(&models).unwrap();
        let mut bd = BatchData::new(&batch);
        let inputs: Vec<[Vec<f64>; 3]> =
            (0..K).map(|_| [uniform_vec(rng, n, 3.0), uniform_vec(rng, n, 4.0), uniform_vec(rng, n, 20.0)]).collect();
        let lanes =
            |k: usize| -> Vec<Lane<K>> { (0..n).map(|i| Lane(std::array::from_fn(|l| inputs[l][k][i]))).collect() };
        let (q, qd, tau) = (lanes(0), lanes(1), lanes(2));
        let (qdd, failed) = aba_batch(&batch, &mut bd, &q, &qd, &tau).unwrap();
        let qdd = qdd.to_vec();
        assert!(failed.is_empty());
        for l in 0..K {
            let mut d = data(&models[l]);
            let expected = aba(&models[l], &mut d, &inputs[l][0], &inputs[l][1], &inputs[l][2]).unwrap();
            for i in 0..n {
                assert_eq!(qdd[i].0[l].to_bits(), expected[i].to_bits(), "{} K={K} lane {l} joint {i}", base.name());
            }
            assert!(bd.lane_error(l).is_none());
        }
    }
}

#[test]
fn every_lane_is_bit_identical_to_the_scalar_aba() {
    let mut r = rng(4242);
    for (_, model) in test_models() {
        check::<1>(&model, &mut r, 3);
        check::<2>(&model, &mut r, 3);
        check::<4>(&model, &mut r, 3);
        check::<8>(&model, &mut r, 3);
        check::<3>(&model, &mut r, 2);
    }
    // The general-axis, prismatic and branched paths, several trees.
    for seed in 0..4 {
        check::<4>(&branched(seed), &mut r, 3);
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
    assert_eq!(bd.lane_error(1), Some(scalar_err.clone()));
    assert!(matches!(scalar_err, DynamicsError::SingularArticulatedInertia { index: 6, .. }));
    for (l, &(qv, qdv, tv)) in [(0.1, 0.5, 1.0), (0.0, 0.0, 0.0), (0.3, 0.25, 3.0)].iter().enumerate() {
        if l == 1 {
            continue;
        }
        let mut d = data(&robot);
        let expected = aba(&robot, &mut d, &[qv; 7], &[qdv; 7], &[tv; 7]).unwrap();
        assert!((0..n).all(|i| qdd[i].0[l] == expected[i]), "lane {l}");
    }
    assert!(qdd.iter().any(|x| x.0[3].is_nan()));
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
