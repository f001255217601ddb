//! The batched plant and simulator against the scalar ones: every lane's
//! numbers identical, bit for bit, whatever the batch width and whatever the
//! other lanes do (diverge, fail, finish early).

use nac_control::*;
use nac_multibody::{JointParams, Model};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn wam() -> Model {
    Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/wam7.urdf")).unwrap()
}

fn links() -> Vec<usize> {
    (0..7).collect()
}

/// A WAM with perturbed (consistent) link parameters and random armature
/// and friction: a different true robot per lane.
fn random_truth(rng: &mut ChaCha8Rng, friction: bool) -> Model {
    let (mut m, _) = perturbed_estimate(&wam(), &links(), 0.3, rng);
    for j in 0..7 {
        let p = JointParams {
            // Not too light: the open-loop PD of `plants_agree` (damping 4 N m s/rad,
            // torque held 1 ms) is unstable on a joint much lighter than this.
            armature: rng.random_range(0.05..0.3),
            viscous: if friction { rng.random_range(0.0..1.0) } else { 0.0 },
            coulomb: if friction { rng.random_range(0.0..1.5) } else { 0.0 },
        };
        m.set_joint_params(j, p).unwrap();
    }
    m
}

/// Open loop with a PD pull towards a random posture, recomputed per lane
/// every millisecond (so the state stays bounded for the whole run):
/// lane by lane the batch must reproduce the scalar plant exactly.
///
/// Lanes with friction take their own smooth-sign width; with `stribeck`,
/// lane 2 (of every four) also a Stribeck effect (which sends the batch's friction
/// lane by lane, while without it the lanes' torques are lane vectors).
fn plants_agree<const K: usize>(integrator: Integrator, lanes: usize, seconds: f64, seed: u64, stribeck: bool) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = 7;
    let mut scalar: Vec<Plant> = (0..lanes)
        .map(|l| {
            let mut p = Plant::new(random_truth(&mut rng, l % 2 == 0), integrator);
            let stiction_ratio = if stribeck && l % 4 == 2 { 1.5 } else { 1.0 };
            let mut sign_velocity = 0.01 + 0.01 * l as f64;
            p.set_friction(PlantFriction { sign_velocity, stiction_ratio, ..PlantFriction::default() }).unwrap();
            let q0: Vec<f64> = (0..n).map(|_| rng.random_range(-1.5..1.5)).collect();
            let qd0: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
            p.reset(&q0, &qd0).unwrap();
            // Widen the smooth sign until the explicit steps are stable
            // (the random armatures can make a joint very light).
            while p.friction_stiffness(1e-4).unwrap() > 0.25 {
                sign_velocity *= 2.0;
                p.set_friction(PlantFriction { sign_velocity, stiction_ratio, ..PlantFriction::default() }).unwrap();
            }
            p
        })
        .collect();
    let targets: Vec<Vec<f64>> = (0..lanes).map(|_| (0..n).map(|_| rng.random_range(-1.0..1.0)).collect()).collect();
    let starts: Vec<Vec<f64>> = scalar.iter().map(|p| p.q().to_vec()).collect();
    let refs: Vec<&Plant> = scalar.iter().collect();
    let mut batch = BatchPlant::<K>::new(&refs).unwrap();
    assert_eq!(batch.lanes(), lanes);
    let (mut q, mut qd, mut u) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let ms = (seconds * 1000.0).round() as usize;
    for tick in 0..ms {
        for (l, p) in scalar.iter_mut().enumerate() {
            for j in 0..n {
                u[j] = -40.0 * (p.q()[j] - targets[l][j]) - 4.0 * p.qd()[j];
            }
            batch.set_torque(l, &u);
            for _ in 0..10 {
                p.step(&u, 1e-4).unwrap_or_else(|e| panic!("lane {l} tick {tick}: {e} q {:?} qd {:?}", p.q(), p.qd()));
            }
        }
        for _ in 0..10 {
            assert!(batch.step(1e-4).is_empty());
        }
        for (l, p) in scalar.iter().enumerate() {
            batch.state(l, &mut q, &mut qd);
            for j in 0..n {
                assert!(
                    q[j].to_bits() == p.q()[j].to_bits() && qd[j].to_bits() == p.qd()[j].to_bits(),
                    "K={K} {integrator:?} lane {l} joint {j} at {tick} ms: {} vs {}",
                    q[j],
                    p.q()[j]
                );
            }
        }
    }
    // The comparison was not of two resting states: every lane moved away
    // from where it started, and stayed bounded.
    for (l, (p, start)) in scalar.iter().zip(&starts).enumerate() {
        let moved = p.q().iter().zip(start).map(|(q, q0)| (q - q0).abs()).fold(0.0, f64::max);
        assert!(moved > 0.1, "lane {l} moved only {moved} rad in {seconds} s");
        assert!(p.q().iter().all(|x| x.is_finite()), "lane {l} ends at q {:?}", p.q());
        assert!(p.qd().iter().all(|x| x.abs() < 50.0), "lane {l} ends at qd {:?}", p.qd());
    }
}

#[test]
fn batched_and_scalar_plants_agree_per_lane_over_a_20_s_trial() {
    plants_agree::<4>(Integrator::SemiImplicitEuler, 3, 20.0, 1, false);
}

#[test]
fn batched_friction_with_a_stribeck_lane_agrees_per_lane() {
    plants_agree::<4>(Integrator::SemiImplicitEuler, 4, 5.0, 6, true);
    plants_agree::<8>(Integrator::Rk4, 6, 0.5, 7, true);
}

#[test]
fn batched_rk4_agrees_for_every_width() {
    plants_agree::<1>(Integrator::Rk4, 1, 0.5, 2, false);
    plants_agree::<2>(Integrator::Rk4, 2, 0.5, 3, false);
    plants_agree::<8>(Integrator::Rk4, 5, 1.0, 4, false);
    plants_agree::<8>(Integrator::SemiImplicitEuler, 8, 1.0, 5, false);
}

/// One closed-loop trial: plant, controller, reference, configuration.
struct Setup {
    plant: Plant,
    controller: AdaptiveController,
    reference: Reference,
    config: SimConfig,
}

fn setup(truth: Model, estimate: Model, law: ControlLaw, adapt: AdaptationLaw, inv_gamma: f64) -> Setup {
    let config = SimConfig { record_every: Some(250), ..SimConfig::default() };
    let adaptation = Adaptation::new(adapt, inv_gamma, &estimate, &links()).unwrap();
    let controller = AdaptiveController::new(law, adaptation, estimate, 1e-3).unwrap();
    Setup {
        plant: Plant::new(truth, config.integrator),
        controller,
        reference: Reference::uniform(7, 0.8, 5.0, 1),
        config,
    }
}

/// A mixed set of trials: the paper's laws on noisy estimates, a payload,
/// computed torque, a realistic plant (friction, encoder noise and
/// quantisation, delay, saturation), one that diverges, one whose plant
/// fails at once, and one with a shorter reference.
fn trials() -> Vec<Setup> {
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    let noisy = |rng: &mut ChaCha8Rng, s: f64| perturbed_estimate(&wam(), &links(), s, rng).0;
    let mut out = Vec::new();
    let e = noisy(&mut rng, 0.2);
    out.push(setup(wam(), e, ControlLaw::paper(), AdaptationLaw::Natural(NaturalStep::Retraction), 1.0));
    let e = noisy(&mut rng, 0.1);
    out.push(setup(random_truth(&mut rng, false), e, ControlLaw::paper(), AdaptationLaw::Euclidean, 5e-5));
    let act =
        ControlLaw::ComputedTorque(ComputedTorqueGains { kp: vec![100.0; 7], kv: vec![20.0; 7], q_weights: None });
    let e = noisy(&mut rng, 0.1);
    out.push(setup(wam(), e, act, AdaptationLaw::ConstPullback, 1.0));
    // Realistic plant.
    let e = noisy(&mut rng, 0.1);
    let mut real = setup(random_truth(&mut rng, true), e, ControlLaw::paper(), AdaptationLaw::Euclidean, 5e-5);
    real.config.sensing = Some(Sensing { resolution: 1e-4, noise_std: 2e-5, velocity_cutoff_hz: 100.0, seed: 5 });
    real.config.delay_ticks = 2;
    real.plant.set_torque_limits(Some(&[25.0, 25.0, 10.0, 10.0, 2.0, 2.0, 0.5])).unwrap();
    out.push(real);
    // Diverges within the round (as in the closed-loop tests).
    let mut r9 = ChaCha8Rng::seed_from_u64(9);
    let e = noisy(&mut r9, 0.4);
    out.push(setup(wam(), e, ControlLaw::paper(), AdaptationLaw::Euclidean, 50.0));
    // An impossible true robot: its dynamics fail at the first plant step.
    let mut broken = wam();
    let mut phi = *broken.link_params(6);
    phi *= -1.0;
    broken.set_link_params(6, &phi);
    out.push(setup(broken, wam(), ControlLaw::paper(), AdaptationLaw::NoAdaptation, 0.0));
    // A shorter reference: finishes first and drops out.
    let e = noisy(&mut rng, 0.3);
    let mut short = setup(wam(), e, ControlLaw::paper(), AdaptationLaw::Natural(NaturalStep::Euler), 1.0);
    short.reference = Reference::uniform(7, 0.5, 2.0, 1);
    out.push(short);
    out
}

fn strip(mut o: SimOutcome) -> SimOutcome {
    o.wall_seconds = 0.0;
    o
}

/// The batched loop of `run` (a function with `simulate_batch`'s
/// signature), named `label` in messages.
type BatchRun<'a> = &'a dyn Fn(
    &mut [Plant],
    &mut [AdaptiveController],
    &[Reference],
    &[SimConfig],
) -> Result<Vec<SimOutcome>, ControlError>;

fn batch_equals_scalar<const K: usize>(make: impl Fn() -> Vec<Setup>) {
    lanes_equal_scalar(&format!("K={K}"), &|p, c, r, s| simulate_batch::<K>(p, c, r, s), make);
}

fn lanes_equal_scalar(label: &str, run: BatchRun<'_>, make: impl Fn() -> Vec<Setup>) {
    let mut final_states = Vec::new();
    let expected: Vec<SimOutcome> = make()
        .into_iter()
        .map(|mut s| {
            let o = strip(simulate(&mut s.plant, &mut s.controller, &s.reference, &s.config).unwrap());
            final_states.push(format!("{:?} {:?}", s.plant.q(), s.plant.qd()));
            o
        })
        .collect();
    let (mut plants, mut controllers, mut references, mut configs) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for s in make() {
        plants.push(s.plant);
        controllers.push(s.controller);
        references.push(s.reference);
        configs.push(s.config);
    }
    let got = run(&mut plants, &mut controllers, &references, &configs).unwrap();
    assert_eq!(got.len(), expected.len());
    for (l, (g, e)) in got.into_iter().zip(&expected).enumerate() {
        // Debug prints every f64 exactly (shortest round trip, the sign of
        // zero, NaN), and NaN != NaN would defeat `==` on a failed lane's record.
        assert_eq!(format!("{:?}", strip(g)), format!("{e:?}"), "{label} trial {l}");
        // The plants are left where `simulate` leaves them.
        assert_eq!(
            format!("{:?} {:?}", plants[l].q(), plants[l].qd()),
            final_states[l],
            "{label} trial {l}: final state"
        );
    }
}

#[test]
fn simulate_batch_equals_simulate_and_a_diverging_lane_stops_alone() {
    // The set really exercises drop-outs: one diverges, one fails, one ends early.
    let mut probe = trials();
    let outs: Vec<SimOutcome> =
        probe.iter_mut().map(|s| simulate(&mut s.plant, &mut s.controller, &s.reference, &s.config).unwrap()).collect();
    assert!(matches!(&outs[4].termination, Termination::Diverged { t, .. } if *t > 0.0 && *t < 5.0));
    assert!(
        matches!(&outs[5].termination, Termination::Diverged { t, reason } if *t == 0.0 && reason.starts_with("plant:"))
    );
    assert_eq!(outs[6].metrics.ticks, 2000);
    assert!(outs[..4].iter().all(|o| o.termination == Termination::Completed && o.metrics.ticks == 5000));
    assert!(outs[3].metrics.saturated_frac > 0.0, "the torque limits bite");
    batch_equals_scalar::<8>(trials);
}

#[test]
fn simulate_batch_is_the_same_for_every_width_and_with_rk4() {
    fn small(rk4: bool) -> Vec<Setup> {
        let mut t: Vec<Setup> = trials().into_iter().take(3).collect();
        for s in &mut t {
            s.reference = Reference::uniform(7, 0.8, 1.0, 1);
            if rk4 {
                s.config.integrator = Integrator::Rk4;
                s.plant = Plant::new(s.plant.model().clone(), Integrator::Rk4);
            }
        }
        t
    }
    batch_equals_scalar::<4>(|| small(false));
    batch_equals_scalar::<3>(|| small(true));
    batch_equals_scalar::<1>(|| small(false).into_iter().take(1).collect());
}

#[test]
fn simulate_lanes_is_simulate_batch_at_a_run_time_width() {
    let small = || {
        let mut t: Vec<Setup> = trials().into_iter().take(3).collect();
        for s in &mut t {
            s.reference = Reference::uniform(7, 0.8, 1.0, 1);
        }
        t
    };
    for width in LANE_WIDTHS {
        lanes_equal_scalar(&format!("width {width}"), &|p, c, r, s| simulate_lanes(width, p, c, r, s), small);
    }
    // A width it is not compiled for is refused, naming the width.
    let t = small();
    let refs: Vec<Reference> = t.iter().map(|s| s.reference.clone()).collect();
    let cfgs: Vec<SimConfig> = t.iter().map(|s| s.config.clone()).collect();
    let (mut plants, mut controllers): (Vec<_>, Vec<_>) = t.into_iter().map(|s| (s.plant, s.controller)).unzip();
    let refused = simulate_lanes(3, &mut plants, &mut controllers, &refs, &cfgs);
    assert!(
        matches!(refused, Err(ControlError::InvalidSetting { what: "batch width", value, .. }) if value == 3.0),
        "{refused:?}"
    );
}

#[test]
fn trials_that_cannot_share_a_batch_are_refused() {
    let mut t: Vec<Setup> = trials().into_iter().take(2).collect();
    t[1].config.plant_rate = 5_000.0;
    let refs: Vec<Reference> = t.iter().map(|s| s.reference.clone()).collect();
    let cfgs: Vec<SimConfig> = t.iter().map(|s| s.config.clone()).collect();
    let (mut plants, mut controllers): (Vec<_>, Vec<_>) = t.into_iter().map(|s| (s.plant, s.controller)).unzip();
    assert!(matches!(
        simulate_batch::<2>(&mut plants, &mut controllers, &refs, &cfgs),
        Err(ControlError::InvalidSetting { .. })
    ));
    let cfgs1 = vec![cfgs[0].clone(); 2];
    assert!(matches!(simulate_batch::<1>(&mut plants, &mut controllers, &refs, &cfgs1), Err(ControlError::Batch(_))));
    assert!(matches!(
        simulate_batch::<2>(&mut plants, &mut controllers[..1], &refs, &cfgs1),
        Err(ControlError::InvalidSetting { .. })
    ));
}

/// The controllers' tick paths around the batched Slotine-Li kernel:
/// diagonal gains (`u = Y Phi - K r`), the exact step in `P^-1`, a
/// composite law, an estimate that cannot share the batch's kernel (another
/// gravity: its lane computes on the controller's own one-lane kernel), and
/// plain batched lanes. Every trial must equal `simulate` bit for bit.
fn tick_paths() -> Vec<Setup> {
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let noisy = |rng: &mut ChaCha8Rng, s: f64| perturbed_estimate(&wam(), &links(), s, rng).0;
    // K = lambda diag(M(0)), as in the closed-loop tests (constant gains much
    // larger on the light wrist are unstable under the 1 kHz hold).
    let m0 = nac_multibody::crba(&wam(), &mut nac_multibody::Data::new(&wam()), &[0.0; 7]).unwrap().clone();
    let k: Vec<f64> = (0..7).map(|i| 8.0 * m0[(i, i)]).collect();
    let diagonal = ControlLaw::SlotineLi(SlotineLiGains::Diagonal { k, lambda: vec![8.0; 7] });
    let mut out = Vec::new();
    let e = noisy(&mut rng, 0.2);
    out.push(setup(wam(), e, ControlLaw::paper(), AdaptationLaw::Natural(NaturalStep::Euler), 1.0));
    let e = noisy(&mut rng, 0.2);
    out.push(setup(wam(), e, diagonal, AdaptationLaw::Euclidean, 5e-5));
    let e = noisy(&mut rng, 0.1);
    out.push(setup(wam(), e, ControlLaw::paper(), AdaptationLaw::Natural(NaturalStep::ExactInverse), 1.0));
    let e = noisy(&mut rng, 0.2);
    let mut composite = setup(wam(), e, ControlLaw::paper(), AdaptationLaw::Natural(NaturalStep::Euler), 1.0);
    composite.controller = composite.controller.with_composite(1.0, 20.0).unwrap();
    out.push(composite);
    let mut e = noisy(&mut rng, 0.1);
    e.set_gravity(nalgebra::Vector3::new(0.0, 0.0, -9.7));
    out.push(setup(wam(), e, ControlLaw::paper(), AdaptationLaw::Euclidean, 5e-5));
    let e = noisy(&mut rng, 0.3);
    out.push(setup(wam(), e, ControlLaw::paper(), AdaptationLaw::ConstPullback, 1.0));
    out
}

#[test]
fn every_tick_path_of_the_batched_controllers_equals_simulate() {
    // The probe: the laws really adapt and the trials complete.
    let mut probe = tick_paths();
    for (i, s) in probe.iter_mut().enumerate() {
        let before = s.controller.estimate().params().to_vec();
        let o = simulate(&mut s.plant, &mut s.controller, &s.reference, &s.config).unwrap();
        assert_eq!(o.termination, Termination::Completed, "trial {i}");
        assert_ne!(s.controller.estimate().params(), &before[..], "the estimate adapts");
    }
    batch_equals_scalar::<8>(tick_paths);
    batch_equals_scalar::<16>(tick_paths);
}

/// More loops than lanes, of unequal lengths (one diverges, one fails at
/// once, one ends early), one that cannot share the batch (another plant
/// rate: it runs alone), one whose settings are refused, all streamed
/// through four lanes: every loop comes back once with its tag, with
/// `simulate`'s outcome, final state and estimate.
#[test]
fn a_stream_refills_its_lanes_and_every_loop_equals_simulate() {
    stream_equals_simulate(8);
    // An odd first loop shapes the batch, and the others run alone: the
    // same outcomes.
    stream_equals_simulate(0);
}

fn stream_equals_simulate(odd: usize) {
    let make = || {
        let mut t: Vec<Setup> = trials().into_iter().chain(tick_paths()).collect();
        t[odd].config.plant_rate = 5_000.0;
        t[9].config.record_every = Some(0);
        t
    };
    let expected: Vec<Result<(String, String), String>> = make()
        .into_iter()
        .map(|mut s| {
            simulate(&mut s.plant, &mut s.controller, &s.reference, &s.config)
                .map(|o| {
                    let state = format!("{:?} {:?} {:?}", s.plant.q(), s.plant.qd(), s.controller.estimate().params());
                    (format!("{:?}", strip(o)), state)
                })
                .map_err(|e| e.to_string())
        })
        .collect();
    assert!(expected[9].is_err(), "a refused setting");
    assert_eq!(expected.len(), 13);
    for width in LANE_WIDTHS {
        // Tags out of order, to check they are handed back, not counted.
        let mut loops = make().into_iter().enumerate().map(|(i, s)| {
            let (plant, controller, reference, config) = (s.plant, s.controller, s.reference, s.config);
            (100 + 7 * i, ClosedLoop { plant, controller, reference, config })
        });
        let mut got: Vec<Option<Result<(String, String), String>>> = vec![None; expected.len()];
        let mut order = Vec::new();
        simulate_stream(width, &mut || loops.next(), &mut |tag, result| {
            let i = (tag - 100) / 7;
            assert!(got[i].is_none(), "loop {i} handed back twice");
            order.push(i);
            got[i] = Some(
                result
                    .map(|f| {
                        let (p, c) = (&f.plant, &f.controller);
                        let state = format!("{:?} {:?} {:?}", p.q(), p.qd(), c.estimate().params());
                        (format!("{:?}", strip(f.outcome)), state)
                    })
                    .map_err(|e| e.to_string()),
            );
        })
        .unwrap();
        for (i, (g, e)) in got.iter().zip(&expected).enumerate() {
            assert_eq!(g.as_ref(), Some(e), "width {width} loop {i}");
        }
        // The lanes were refilled: loops ended before later ones started.
        assert_ne!(order, (0..expected.len()).collect::<Vec<_>>(), "width {width}");
    }
    // A width it is not compiled for takes no loop.
    let mut taken = 0;
    let refused = simulate_stream(
        3,
        &mut || {
            taken += 1;
            None
        },
        &mut |_, _| panic!("no loop runs"),
    );
    assert!(matches!(refused, Err(ControlError::InvalidSetting { what: "batch width", .. })), "{refused:?}");
    assert_eq!(taken, 0);
}
