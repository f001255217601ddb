//! The control tick and the plant step allocate nothing: checked with a
//! counting global allocator (this test binary only).
#![allow(unsafe_code)]

use nac_control::*;
use nac_multibody::Model;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// Every law that adapts, with each step of the natural law.
const ADAPTIVE_LAWS: [AdaptationLaw; 5] = [
    AdaptationLaw::Euclidean,
    AdaptationLaw::ConstPullback,
    AdaptationLaw::Natural(NaturalStep::Euler),
    AdaptationLaw::Natural(NaturalStep::ExactInverse),
    AdaptationLaw::Natural(NaturalStep::Retraction),
];

struct Counting;

thread_local! {
    /// Allocations made by this thread (tests run on several threads at once).
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

// SAFETY: forwards to the system allocator and only counts calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_during(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

#[test]
fn the_counter_sees_allocations() {
    let n = allocations_during(|| {
        std::hint::black_box(vec![1u8; 16]);
    });
    assert_eq!(n, 1);
}

#[test]
fn control_ticks_and_plant_steps_do_not_allocate() {
    let truth = Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/wam7.urdf")).unwrap();
    let mut est = truth.clone();
    let p: Vec<f64> = truth.params().iter().map(|x| x * 1.1).collect();
    est.set_params(&p).unwrap();
    let links: Vec<usize> = (0..7).collect();
    let reference = Reference::uniform(7, 0.8, 5.0, 1);
    let mut d = Desired::zeros(7);
    reference.eval(0.7, &mut d);
    let q: Vec<f64> = d.q.iter().map(|x| x + 0.01).collect();
    let qd: Vec<f64> = d.qd.iter().map(|x| x - 0.01).collect();
    let qdd = vec![0.1; 7];
    let act =
        ControlLaw::ComputedTorque(ComputedTorqueGains { kp: vec![100.0; 7], kv: vec![20.0; 7], q_weights: None });
    let laws = AdaptationLaw::ALL;
    for control in [ControlLaw::paper(), act] {
        for law in laws {
            let a = Adaptation::new(law, law.paper_inv_gamma(), &est, &links).unwrap();
            let mut c = AdaptiveController::new(control.clone(), a, est.clone(), 1e-3).unwrap();
            c.tick(&q, &qd, &qdd, &d).unwrap(); // warm-up
            let n = allocations_during(|| {
                for _ in 0..100 {
                    c.tick(&q, &qd, &qdd, &d).unwrap();
                }
            });
            assert_eq!(n, 0, "{} / {}: {n} allocations in 100 ticks", control.name(), law.name());
        }
    }
    // Links and joint parameters adapted, with friction compensation.
    let mut est_j = est.clone();
    let mut truth_j = truth.clone();
    for j in 0..7 {
        let p = nac_multibody::JointParams { armature: 0.05, viscous: 0.1, coulomb: 0.2 };
        est_j.set_joint_params(j, p).unwrap();
        truth_j.set_joint_params(j, p).unwrap();
    }
    for law in ADAPTIVE_LAWS {
        let a = Adaptation::new(law, law.paper_inv_gamma(), &est_j, &links)
            .unwrap()
            .with_joints(&links, JointParamSelection::ALL, &est_j, None)
            .unwrap();
        let mut c = AdaptiveController::new(ControlLaw::paper(), a, est_j.clone(), 1e-3).unwrap();
        c.tick(&q, &qd, &qdd, &d).unwrap();
        let n = allocations_during(|| {
            for _ in 0..100 {
                c.tick(&q, &qd, &qdd, &d).unwrap();
            }
        });
        assert_eq!(n, 0, "{} with joint parameters: {n} allocations in 100 ticks", law.name());
    }
    let mut sensor =
        Sensor::new(7, &Sensing { resolution: 1e-4, noise_std: 1e-4, velocity_cutoff_hz: 50.0, seed: 1 }, 1e-3)
            .unwrap();
    let n = allocations_during(|| {
        for _ in 0..100 {
            sensor.measure(&q, &qd);
        }
    });
    assert_eq!(n, 0, "sensor: {n} allocations");
    for integrator in [Integrator::SemiImplicitEuler, Integrator::Rk4] {
        let mut plant = Plant::new(truth_j.clone(), integrator);
        plant.set_torque_limits(Some(&[5.0; 7])).unwrap();
        plant.reset(&q, &qd).unwrap();
        let mut u = vec![10.0; 7];
        let n = allocations_during(|| {
            for _ in 0..100 {
                plant.saturate(&mut u);
                plant.step(&u, 1e-4).unwrap();
            }
        });
        assert_eq!(n, 0, "{} with friction: {n} allocations in 100 steps", integrator.name());
    }
    for integrator in [Integrator::SemiImplicitEuler, Integrator::Rk4] {
        let mut plant = Plant::new(truth.clone(), integrator);
        plant.reset(&q, &qd).unwrap();
        let u = vec![0.5; 7];
        let n = allocations_during(|| {
            for _ in 0..100 {
                plant.step(&u, 1e-4).unwrap();
            }
        });
        assert_eq!(n, 0, "{}: {n} allocations in 100 steps", integrator.name());
    }
}

#[test]
fn dynamics_algorithms_do_not_allocate() {
    use nac_multibody::*;
    let model = Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/wam7.urdf")).unwrap();
    let mut data = Data::new(&model);
    let (q, qd, a) = ([0.1; 7], [0.2; 7], [0.3; 7]);
    let mut b = [0.0; 70];
    let mut x = [1.0; 7];
    let n = allocations_during(|| {
        rnea(&model, &mut data, &q, &qd, &a).unwrap();
        slotine_li(&model, &mut data, &q, &qd, &a, &a).unwrap();
        slotine_li_with_adjoint(&model, &mut data, &q, &qd, &a, &a, &qd, &mut b).unwrap();
        slotine_li_regressor(&model, &mut data, &q, &qd, &a, &a).unwrap();
        crba(&model, &mut data, &q).unwrap();
        coriolis_matrix(&model, &mut data, &q, &qd).unwrap();
        aba(&model, &mut data, &q, &qd, &a).unwrap();
        forward_dynamics_crba(&model, &mut data, &q, &qd, &a).unwrap();
        mass_matrix_solve(&model, &mut data, &q, &mut x).unwrap();
        gravity_torques(&model, &mut data, &q).unwrap();
        kinetic_energy(&model, &mut data, &q, &qd).unwrap();
        potential_energy(&model, &mut data, &q).unwrap();
        let sign = SignFunction::Tanh { velocity_scale: 0.05 };
        joint_regressor(&model, &mut data, &qd, &a, sign).unwrap();
        friction_torques(&model, &qd, sign, &mut x).unwrap();
    });
    assert_eq!(n, 0, "{n} allocations");
}

#[test]
fn batched_plant_steps_and_the_batched_aba_do_not_allocate() {
    use nac_multibody::batch::{BatchData, BatchModel, Lane, aba_batch};
    let mut truth =
        Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/wam7.urdf")).unwrap();
    let batch = BatchModel::<8>::new(&[truth.clone()]).unwrap();
    let mut data = BatchData::new(&batch);
    let x = vec![Lane::<8>::splat(0.3); 7];
    let n = allocations_during(|| {
        for _ in 0..10 {
            aba_batch(&batch, &mut data, &x, &x, &x).unwrap();
        }
    });
    assert_eq!(n, 0, "{n} allocations in 10 batched ABA calls");
    // With friction in some lanes, both integrators.
    let friction = nac_multibody::JointParams { armature: 0.1, viscous: 0.5, coulomb: 0.8 };
    for j in 0..7 {
        truth.set_joint_params(j, friction).unwrap();
    }
    for integrator in [Integrator::SemiImplicitEuler, Integrator::Rk4] {
        let plants = [Plant::new(truth.clone(), integrator), Plant::new(truth.clone(), integrator)];
        let refs: Vec<&Plant> = plants.iter().collect();
        let mut b = BatchPlant::<4>::new(&refs).unwrap();
        b.set_torque(0, &[0.5; 7]);
        b.step(1e-4);
        let n = allocations_during(|| {
            for _ in 0..100 {
                assert!(b.step(1e-4).is_empty());
            }
        });
        assert_eq!(n, 0, "{}: {n} allocations in 100 batched steps", integrator.name());
    }
}

#[test]
fn composite_ticks_and_the_filtered_regressor_do_not_allocate() {
    let truth = Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/wam7.urdf")).unwrap();
    let mut est = truth.clone();
    let p: Vec<f64> = truth.params().iter().map(|x| x * 1.1).collect();
    est.set_params(&p).unwrap();
    let links: Vec<usize> = (0..7).collect();
    let reference = Reference::uniform(7, 0.8, 5.0, 1);
    let mut d = Desired::zeros(7);
    reference.eval(0.7, &mut d);
    let q: Vec<f64> = d.q.iter().map(|x| x + 0.01).collect();
    let qd: Vec<f64> = d.qd.iter().map(|x| x - 0.01).collect();
    let qdd = vec![0.0; 7];
    for law in ADAPTIVE_LAWS {
        let a = Adaptation::new(law, law.paper_inv_gamma(), &est, &links).unwrap();
        let mut c = AdaptiveController::new(ControlLaw::paper(), a, est.clone(), 1e-3)
            .unwrap()
            .with_composite(1e-3, 20.0)
            .unwrap();
        c.tick(&q, &qd, &qdd, &d).unwrap();
        let n = allocations_during(|| {
            for _ in 0..100 {
                c.tick(&q, &qd, &qdd, &d).unwrap();
            }
        });
        assert_eq!(n, 0, "composite {}: {n} allocations in 100 ticks", law.name());
    }
    let mut data = nac_multibody::Data::new(&truth);
    let mut f = nac_multibody::FilteredRegressor::new(&truth, 20.0, 1e-3, None).unwrap();
    let mut e = vec![0.0; 7];
    let phi = truth.params();
    f.update(&truth, &mut data, &q, &qd, &qdd).unwrap();
    let n = allocations_during(|| {
        for _ in 0..100 {
            f.update(&truth, &mut data, &q, &qd, &qdd).unwrap();
            f.prediction_error(&phi, &mut e).unwrap();
        }
    });
    assert_eq!(n, 0, "filtered regressor: {n} allocations in 100 updates");
}

#[test]
fn indirect_ticks_between_solves_do_not_allocate() {
    let truth = Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/wam7.urdf")).unwrap();
    let reference = Reference::uniform(7, 0.8, 5.0, 1);
    let mut d = Desired::zeros(7);
    reference.eval(0.7, &mut d);
    let q: Vec<f64> = d.q.iter().map(|x| x + 0.01).collect();
    let qd: Vec<f64> = d.qd.iter().map(|x| x - 0.01).collect();
    let qdd = vec![0.0; 7];
    let a = Adaptation::new(AdaptationLaw::NoAdaptation, 0.0, &truth, &[6]).unwrap();
    // One solve every 1000 ticks: the 998 ticks after the warm-up hold none.
    let settings = IndirectSettings { update_period: 1.0, ..IndirectSettings::default() };
    let mut c =
        AdaptiveController::new(ControlLaw::paper(), a, truth.clone(), 1e-3).unwrap().with_indirect(settings).unwrap();
    c.tick(&q, &qd, &qdd, &d).unwrap();
    let n = allocations_during(|| {
        for _ in 0..998 {
            c.tick(&q, &qd, &qdd, &d).unwrap();
        }
    });
    assert_eq!(n, 0, "indirect: {n} allocations in 998 ticks without a solve");
    assert_eq!(c.indirect().unwrap().solves(), 0);
    c.tick(&q, &qd, &qdd, &d).unwrap();
    assert_eq!(c.indirect().unwrap().solves(), 1);
}
