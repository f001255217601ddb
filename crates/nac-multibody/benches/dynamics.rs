//! Benchmarks of the dynamics algorithms on the WAM (`cargo bench -p nac-multibody`).

use divan::black_box;
use nac_multibody::{Data, Model};

fn main() {
    divan::main();
}

fn wam() -> (Model, Data) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/wam7.urdf");
    let model = Model::from_urdf_file(path).expect("bundled WAM loads");
    let data = Data::new(&model);
    (model, data)
}

fn state(n: usize, k: f64) -> Vec<f64> {
    (0..n).map(|i| (0.37 * (i as f64 + 1.0) * k).sin()).collect()
}

#[divan::bench]
fn rnea(bencher: divan::Bencher<'_, '_>) {
    let (model, mut data) = wam();
    let (q, qd, qdd) = (state(7, 1.0), state(7, 2.0), state(7, 3.0));
    bencher.bench_local(|| {
        nac_multibody::rnea(&model, &mut data, black_box(&q), black_box(&qd), black_box(&qdd)).unwrap()[0]
    });
}

#[divan::bench]
fn gravity(bencher: divan::Bencher<'_, '_>) {
    let (model, mut data) = wam();
    let q = state(7, 1.0);
    bencher.bench_local(|| nac_multibody::gravity_torques(&model, &mut data, black_box(&q)).unwrap()[0]);
}

/// The generalised gravity the way it was computed before issue 10, for comparison.
#[divan::bench]
fn gravity_by_rnea(bencher: divan::Bencher<'_, '_>) {
    let (model, mut data) = wam();
    let (q, zero) = (state(7, 1.0), vec![0.0; 7]);
    bencher.bench_local(|| nac_multibody::rnea(&model, &mut data, black_box(&q), &zero, &zero).unwrap()[0]);
}

#[divan::bench]
fn slotine_li(bencher: divan::Bencher<'_, '_>) {
    let (model, mut data) = wam();
    let (q, qd, v, a) = (state(7, 1.0), state(7, 2.0), state(7, 3.0), state(7, 4.0));
    bencher.bench_local(|| {
        nac_multibody::slotine_li(&model, &mut data, black_box(&q), black_box(&qd), black_box(&v), black_box(&a))
            .unwrap()[0]
    });
}

#[divan::bench]
fn slotine_li_with_adjoint(bencher: divan::Bencher<'_, '_>) {
    let (model, mut data) = wam();
    let (q, qd, v, a, r) = (state(7, 1.0), state(7, 2.0), state(7, 3.0), state(7, 4.0), state(7, 5.0));
    let mut b = vec![0.0; 70];
    bencher.bench_local(|| {
        nac_multibody::slotine_li_with_adjoint(&model, &mut data, &q, &qd, black_box(&v), &a, black_box(&r), &mut b)
            .unwrap()[0]
    });
}

#[divan::bench]
fn regressor_slotine_li(bencher: divan::Bencher<'_, '_>) {
    let (model, mut data) = wam();
    let (q, qd, v, a) = (state(7, 1.0), state(7, 2.0), state(7, 3.0), state(7, 4.0));
    bencher.bench_local(|| {
        nac_multibody::slotine_li_regressor(&model, &mut data, black_box(&q), &qd, &v, &a).unwrap()[(0, 0)]
    });
}

#[divan::bench]
fn regressor_joint_torque(bencher: divan::Bencher<'_, '_>) {
    let (model, mut data) = wam();
    let (q, qd, qdd) = (state(7, 1.0), state(7, 2.0), state(7, 3.0));
    bencher.bench_local(|| nac_multibody::regressor(&model, &mut data, black_box(&q), &qd, &qdd).unwrap()[(0, 0)]);
}

#[divan::bench]
fn crba(bencher: divan::Bencher<'_, '_>) {
    let (model, mut data) = wam();
    let q = state(7, 1.0);
    bencher.bench_local(|| nac_multibody::crba(&model, &mut data, black_box(&q)).unwrap()[(0, 0)]);
}

#[divan::bench]
fn coriolis_matrix(bencher: divan::Bencher<'_, '_>) {
    let (model, mut data) = wam();
    let (q, qd) = (state(7, 1.0), state(7, 2.0));
    bencher.bench_local(|| nac_multibody::coriolis_matrix(&model, &mut data, black_box(&q), &qd).unwrap()[(0, 1)]);
}

#[divan::bench]
fn aba(bencher: divan::Bencher<'_, '_>) {
    let (model, mut data) = wam();
    let (q, qd, tau) = (state(7, 1.0), state(7, 2.0), state(7, 3.0));
    bencher.bench_local(|| nac_multibody::aba(&model, &mut data, black_box(&q), &qd, &tau).unwrap()[0]);
}

#[divan::bench]
fn forward_dynamics_crba_cholesky(bencher: divan::Bencher<'_, '_>) {
    let (model, mut data) = wam();
    let (q, qd, tau) = (state(7, 1.0), state(7, 2.0), state(7, 3.0));
    bencher
        .bench_local(|| nac_multibody::forward_dynamics_crba(&model, &mut data, black_box(&q), &qd, &tau).unwrap()[0]);
}
