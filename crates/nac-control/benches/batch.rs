//! Trials per second per core, scalar against batched
//! (`cargo bench -p nac-control --bench batch`). One iteration runs `K`
//! whole trials of the paper's setting (Slotine-Li with Remark 1's gains,
//! the natural law, 10 kHz plant, 1 kHz control, one 5 s round) on one
//! thread; divan's item counter turns that into trials per second.

use divan::Bencher;
use divan::counter::ItemsCount;
use nac_control::{
    Adaptation, AdaptationLaw, AdaptiveController, ControlLaw, NaturalStep, Plant, Reference, SimConfig, simulate,
    simulate_batch,
};
use nac_multibody::{JointKind, JointLimits, Model, ModelBuilder};
use nac_spatial::{Inertia, Mat3, Se3, Vec3};

fn main() {
    divan::main();
}

fn wam() -> Model {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/wam7.urdf");
    Model::from_urdf_file(path).expect("bundled WAM loads")
}

/// The 6-DOF arm of `nac-multibody`'s batch benchmark: UR5 kinematics and
/// link masses (after Universal Robots' `ur_description` URDF), solid
/// cylinder inertias.
fn six_dof() -> Model {
    let half_pi = std::f64::consts::FRAC_PI_2;
    let joints: [(Vec3, Vec3, Vec3, f64, f64, f64); 6] = [
        (Vec3::new(0.0, 0.0, 0.089159), Vec3::zeros(), Vec3::z(), 3.7, 0.1, 0.06),
        (Vec3::new(0.0, 0.13585, 0.0), Vec3::new(0.0, half_pi, 0.0), Vec3::y(), 8.393, 0.425, 0.06),
        (Vec3::new(0.0, -0.1197, 0.425), Vec3::zeros(), Vec3::y(), 2.275, 0.39225, 0.05),
        (Vec3::new(0.0, 0.0, 0.39225), Vec3::new(0.0, half_pi, 0.0), Vec3::y(), 1.219, 0.1, 0.04),
        (Vec3::new(0.0, 0.093, 0.0), Vec3::zeros(), Vec3::z(), 1.219, 0.1, 0.04),
        (Vec3::new(0.0, 0.0, 0.09465), Vec3::zeros(), Vec3::y(), 0.1879, 0.05, 0.04),
    ];
    let mut b = ModelBuilder::new("six-dof");
    for (i, (xyz, rpy, axis, m, l, r)) in joints.into_iter().enumerate() {
        let (ixx, izz) = (m * (3.0 * r * r + l * l) / 12.0, m * r * r / 2.0);
        let inertia = Inertia::from_mass_com_inertia(
            m,
            Vec3::new(0.0, 0.0, l / 2.0),
            Mat3::from_diagonal(&Vec3::new(ixx, ixx, izz)),
        );
        b.add_body(
            format!("link{i}"),
            i.checked_sub(1),
            format!("joint{i}"),
            JointKind::Revolute,
            axis,
            Se3::from_xyz_rpy(xyz, rpy),
            JointLimits::NONE,
            inertia.to_phi(),
        )
        .unwrap();
    }
    b.build(true).unwrap()
}

fn robot(name: &str) -> Model {
    if name == "wam" { wam() } else { six_dof() }
}

const ROBOTS: [&str; 2] = ["wam", "six-dof"];

/// Trial `l`: the robot, an estimate scaled by `1.1 + 0.01 l` (consistent),
/// the natural law at the paper's gain.
fn trial(truth: &Model, l: usize) -> (Plant, AdaptiveController) {
    let mut est = truth.clone();
    let p: Vec<f64> = est.params().iter().map(|x| x * (1.1 + 0.01 * l as f64)).collect();
    est.set_params(&p).unwrap();
    let links: Vec<usize> = (0..truth.nv()).collect();
    let law = AdaptationLaw::Natural(NaturalStep::Euler);
    let adaptation = Adaptation::new(law, law.paper_inv_gamma(), &est, &links).unwrap();
    let controller = AdaptiveController::new(ControlLaw::paper(), adaptation, est, 1e-3).unwrap();
    (Plant::new(truth.clone(), SimConfig::default().integrator), controller)
}

#[divan::bench(args = ROBOTS, sample_count = 5, sample_size = 1)]
fn trials_scalar(bencher: Bencher<'_, '_>, name: &str) {
    let truth = robot(name);
    let reference = Reference::uniform(truth.nv(), 0.8, 5.0, 1);
    let config = SimConfig::default();
    bencher.counter(ItemsCount::new(1usize)).bench_local(|| {
        let (mut plant, mut c) = trial(&truth, 0);
        simulate(&mut plant, &mut c, &reference, &config).unwrap().metrics.rms_deg
    });
}

#[divan::bench(args = ROBOTS, consts = [1, 2, 4, 8, 16], sample_count = 5, sample_size = 1)]
fn trials_batched<const K: usize>(bencher: Bencher<'_, '_>, name: &str) {
    let truth = robot(name);
    let references = vec![Reference::uniform(truth.nv(), 0.8, 5.0, 1); K];
    let configs = vec![SimConfig::default(); K];
    bencher.counter(ItemsCount::new(K)).bench_local(|| {
        let (mut plants, mut controllers): (Vec<_>, Vec<_>) = (0..K).map(|l| trial(&truth, l)).unzip();
        simulate_batch::<K>(&mut plants, &mut controllers, &references, &configs).unwrap()[0].metrics.rms_deg
    });
}
