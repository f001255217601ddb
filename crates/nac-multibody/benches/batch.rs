//! The batched articulated-body algorithm against the scalar one, per trial
//! (`cargo bench -p nac-multibody --bench batch`): ns per call, and with
//! divan's item counter the throughput in trial-steps per second.

use divan::counter::ItemsCount;
use divan::{Bencher, black_box};
use nac_multibody::batch::{BatchData, BatchModel, Lane, SlotineLiBatch, aba_batch};
use nac_multibody::{Data, JointKind, JointLimits, Model, ModelBuilder, aba, slotine_li_with_adjoint};
use nac_spatial::{Inertia, Mat3, Se3, Vec3};

fn main() {
    divan::main();
}

fn wam() -> Model {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/wam7.urdf");
    Model::from_urdf_file(path).expect("bundled WAM loads")
}

/// A 6-DOF arm with the kinematics and link masses of the UR5 (joint
/// placements and axes as in Universal Robots' `ur_description` URDF:
/// base yaw, three parallel pitch joints, a yaw and a pitch wrist joint;
/// masses 3.7, 8.393, 2.275, 1.219, 1.219, 0.1879 kg). The inertias are
/// those of solid cylinders along each link, enough for timing.
fn six_dof() -> Model {
    let half_pi = std::f64::consts::FRAC_PI_2;
    let joints: [(Vec3, Vec3, Vec3, f64, f64, f64); 6] = [
        // (origin xyz, origin rpy, axis, mass, length, radius)
        (Vec3::new(0.0, 0.0, 0.089159), Vec3::zeros(), Vec3::z(), 3.7, 0.1, 0.06),
        (Vec3::new(0.0, 0.13585, 0.0), Vec3::new(0.0, half_pi, 0.0), Vec3::y(), 8.393, 0.425, 0.06),
        (Vec3::new(0.0, -0.1197, 0.425), Vec3::zeros(), Vec3::y(), 2.275, 0.39225, 0.05),
        (Vec3::new(0.0, 0.0, 0.39225), Vec3::new(0.0, half_pi, 0.0), Vec3::y(), 1.219, 0.1, 0.04),
        (Vec3::new(0.0, 0.093, 0.0), Vec3::zeros(), Vec3::z(), 1.219, 0.1, 0.04),
        (Vec3::new(0.0, 0.0, 0.09465), Vec3::zeros(), Vec3::y(), 0.1879, 0.05, 0.04),
    ];
    let mut b = ModelBuilder::new("six-dof");
    for (i, (xyz, rpy, axis, m, l, r)) in joints.into_iter().enumerate() {
        // A solid cylinder along z, centred at l/2.
        let (ixx, izz) = (m * (3.0 * r * r + l * l) / 12.0, m * r * r / 2.0);
        let inertia = Inertia::from_mass_com_inertia(
            m,
            Vec3::new(0.0, 0.0, l / 2.0),
            Mat3::from_diagonal(&Vec3::new(ixx, ixx, izz)),
        );
        let parent = i.checked_sub(1);
        b.add_body(
            format!("link{i}"),
            parent,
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

fn state(n: usize, k: f64, lane: usize) -> Vec<f64> {
    (0..n).map(|i| (0.37 * (i as f64 + 1.0) * k + 0.1 * lane as f64).sin()).collect()
}

fn robot(name: &str) -> Model {
    if name == "wam" { wam() } else { six_dof() }
}

const ROBOTS: [&str; 2] = ["wam", "six-dof"];

#[divan::bench(args = ROBOTS)]
fn aba_scalar(bencher: Bencher<'_, '_>, name: &str) {
    let model = robot(name);
    let n = model.nv();
    let mut data = Data::new(&model);
    let (q, qd, tau) = (state(n, 1.0, 0), state(n, 2.0, 0), state(n, 3.0, 0));
    bencher
        .counter(ItemsCount::new(1usize))
        .bench_local(|| aba(&model, &mut data, black_box(&q), black_box(&qd), black_box(&tau)).unwrap()[0]);
}

#[divan::bench(args = ROBOTS, consts = [1, 2, 4, 8, 16])]
fn aba_batched<const K: usize>(bencher: Bencher<'_, '_>, name: &str) {
    let model = robot(name);
    let n = model.nv();
    let batch = BatchModel::<K>::new(&[model]).unwrap();
    let mut data = BatchData::new(&batch);
    let lanes = |k: f64| -> Vec<Lane<K>> {
        let per_lane: Vec<Vec<f64>> = (0..K).map(|l| state(n, k, l)).collect();
        (0..n).map(|i| Lane(std::array::from_fn(|l| per_lane[l][i]))).collect()
    };
    let (q, qd, tau) = (lanes(1.0), lanes(2.0), lanes(3.0));
    bencher.counter(ItemsCount::new(K)).bench_local(|| {
        aba_batch(&batch, &mut data, black_box(&q), black_box(&qd), black_box(&tau)).unwrap().0[0].0[0]
    });
}

/// The controller's half: Slotine-Li torque and adaptation signal, scalar.
#[divan::bench(args = ROBOTS)]
fn slotine_li_adjoint_scalar(bencher: Bencher<'_, '_>, name: &str) {
    let model = robot(name);
    let n = model.nv();
    let mut data = Data::new(&model);
    let (q, qd, v, a, r) = (state(n, 1.0, 0), state(n, 2.0, 0), state(n, 2.5, 0), state(n, 3.0, 0), state(n, 4.0, 0));
    let mut b = vec![0.0; 10 * n];
    bencher
        .counter(ItemsCount::new(1usize))
        .bench_local(|| slotine_li_with_adjoint(&model, &mut data, black_box(&q), &qd, &v, &a, &r, &mut b).unwrap()[0]);
}

/// The same for `K` controllers at once (each lane with its own parameters).
#[divan::bench(args = ROBOTS, consts = [1, 4, 8, 16])]
fn slotine_li_adjoint_batched<const K: usize>(bencher: Bencher<'_, '_>, name: &str) {
    let model = robot(name);
    let n = model.nv();
    let batch = BatchModel::<K>::new(std::slice::from_ref(&model)).unwrap();
    let mut work = SlotineLiBatch::new(&batch);
    for l in 0..K {
        work.set_lane(l, &model);
    }
    let lanes = |k: f64| -> Vec<Lane<K>> {
        let per_lane: Vec<Vec<f64>> = (0..K).map(|l| state(n, k, l)).collect();
        (0..n).map(|i| Lane(std::array::from_fn(|l| per_lane[l][i]))).collect()
    };
    let (q, qd, v, a, r) = (lanes(1.0), lanes(2.0), lanes(2.5), lanes(3.0), lanes(4.0));
    bencher.counter(ItemsCount::new(K)).bench_local(|| {
        work.compute(&batch, black_box(&q), &qd, &v, &a, &r).unwrap();
        work.tau()[0].0[0]
    });
}
