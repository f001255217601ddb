//! Benchmarks of one 1 kHz control-and-adaptation tick on the WAM per law,
//! and of whole simulated trials (`cargo bench -p nac-control`).

use divan::black_box;
use nac_control::{
    Adaptation, AdaptationLaw, AdaptiveController, ControlLaw, Desired, Integrator, JointParamSelection, NaturalStep,
    Plant, Reference, SimConfig, simulate,
};
use nac_multibody::Model;

fn main() {
    divan::main();
}

fn wam() -> Model {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/wam7.urdf");
    Model::from_urdf_file(path).expect("bundled WAM loads")
}

/// The WAM with every parameter scaled by 1.1 (a consistent estimate).
fn estimate() -> Model {
    let mut m = wam();
    let p: Vec<f64> = m.params().iter().map(|x| x * 1.1).collect();
    m.set_params(&p).unwrap();
    m
}

fn controller(law: AdaptationLaw) -> AdaptiveController {
    let est = estimate();
    let links: Vec<usize> = (0..7).collect();
    let adaptation = Adaptation::new(law, law.paper_inv_gamma(), &est, &links).unwrap();
    AdaptiveController::new(ControlLaw::paper(), adaptation, est, 1e-3).unwrap()
}

/// Ticks a copy of `controller` at one state, back to `controller`'s state
/// every [`TICKS_PER_RESET`] ticks. Ticking on and on at a fixed tracking
/// error would integrate the same adaptation signal without end: with
/// `--sample-count 300 --sample-size 100` (30,000 ticks, half a minute of
/// a constant error)
/// the natural law's estimate went non-finite. The reset, one copy per
/// 1,000 ticks, adds well under 1 % to the time per tick.
fn bench_tick(
    bencher: divan::Bencher<'_, '_>,
    controller: &AdaptiveController,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    desired: &Desired,
) {
    let mut c = controller.clone();
    let mut ticks = 0;
    bencher.bench_local(|| {
        if ticks == TICKS_PER_RESET {
            c.clone_from(controller);
            ticks = 0;
        }
        ticks += 1;
        c.tick(black_box(q), black_box(qd), qdd, desired).unwrap()[0]
    });
}

/// How many ticks [`bench_tick`] takes from one state: one second of
/// control at 1 kHz.
const TICKS_PER_RESET: u32 = 1000;

#[divan::bench(args = AdaptationLaw::ALL.map(|l| l.name()))]
fn control_tick(bencher: divan::Bencher<'_, '_>, name: &str) {
    let c = controller(AdaptationLaw::from_name(name).unwrap());
    let reference = Reference::uniform(7, 0.8, 5.0, 4);
    let mut desired = Desired::zeros(7);
    reference.eval(1.234, &mut desired);
    let q: Vec<f64> = desired.q.iter().map(|x| x + 0.01).collect();
    let qd: Vec<f64> = desired.qd.iter().map(|x| x - 0.02).collect();
    let qdd = vec![0.0; 7];
    bench_tick(bencher, &c, &q, &qd, &qdd, &desired);
}

/// One tick with links and all joint parameters adapted (and friction
/// compensated), per law.
#[divan::bench(args = ["euclidean", "const-pullback", "natural", "natural-exact-inverse", "natural-retraction"])]
fn control_tick_with_joint_params(bencher: divan::Bencher<'_, '_>, name: &str) {
    let law = AdaptationLaw::from_name(name).unwrap();
    let mut est = estimate();
    for j in 0..7 {
        est.set_joint_params(j, nac_multibody::JointParams { armature: 0.05, viscous: 0.1, coulomb: 0.2 }).unwrap();
    }
    let links: Vec<usize> = (0..7).collect();
    let adaptation = Adaptation::new(law, law.paper_inv_gamma(), &est, &links)
        .unwrap()
        .with_joints(&links, JointParamSelection::ALL, &est, None)
        .unwrap();
    let c = AdaptiveController::new(ControlLaw::paper(), adaptation, est, 1e-3).unwrap();
    let reference = Reference::uniform(7, 0.8, 5.0, 4);
    let mut desired = Desired::zeros(7);
    reference.eval(1.234, &mut desired);
    let q: Vec<f64> = desired.q.iter().map(|x| x + 0.01).collect();
    let qd: Vec<f64> = desired.qd.iter().map(|x| x - 0.02).collect();
    let qdd = vec![0.0; 7];
    bench_tick(bencher, &c, &q, &qd, &qdd, &desired);
}

#[divan::bench(args = [Integrator::SemiImplicitEuler, Integrator::Rk4].map(|i| i.name()), sample_count = 3, sample_size = 1)]
fn trial_20s_natural(bencher: divan::Bencher<'_, '_>, integrator: &str) {
    let integrator = Integrator::from_name(integrator).unwrap();
    bencher.bench_local(|| {
        let mut c = controller(AdaptationLaw::Natural(NaturalStep::Euler));
        let mut plant = Plant::new(wam(), integrator);
        let cfg = SimConfig { integrator, ..SimConfig::default() };
        simulate(&mut plant, &mut c, &Reference::uniform(7, 0.8, 5.0, 4), &cfg).unwrap().metrics.rms_deg
    });
}

/// One composite tick (`b + kappa W^T e`, filtered regressor of bandwidth
/// 20 rad/s) per law.
#[divan::bench(args = ["euclidean", "natural", "natural-retraction"])]
fn composite_tick(bencher: divan::Bencher<'_, '_>, name: &str) {
    let c = controller(AdaptationLaw::from_name(name).unwrap()).with_composite(0.05, 20.0).unwrap();
    let reference = Reference::uniform(7, 0.8, 5.0, 4);
    let mut desired = Desired::zeros(7);
    reference.eval(1.234, &mut desired);
    let q: Vec<f64> = desired.q.iter().map(|x| x + 0.01).collect();
    let qd: Vec<f64> = desired.qd.iter().map(|x| x - 0.02).collect();
    let qdd = vec![0.0; 7];
    bench_tick(bencher, &c, &q, &qd, &qdd, &desired);
}
