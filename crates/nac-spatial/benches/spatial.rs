//! Benchmarks of the spatial-algebra primitives (`cargo bench -p nac-spatial`).

use divan::black_box;
use nac_spatial::{BodyRegressor, Inertia, Mat3, Motion, Se3, Vec3, body_regressor, body_regressor_transpose_apply};

fn main() {
    divan::main();
}

fn sample_transform() -> Se3 {
    Se3::from_xyz_rpy(Vec3::new(0.045, -0.3, 0.55), Vec3::new(0.3, -1.2, 2.0))
}

fn sample_motion(k: f64) -> Motion {
    Motion::new(Vec3::new(0.3 * k, -0.2, 0.9), Vec3::new(-0.5, 0.4 * k, 0.1))
}

#[divan::bench]
fn act_motion(bencher: divan::Bencher<'_, '_>) {
    let x = sample_transform();
    let m = sample_motion(1.0);
    bencher.bench(|| black_box(&x).act_motion(black_box(&m)));
}

#[divan::bench]
fn inv_act_force(bencher: divan::Bencher<'_, '_>) {
    let x = sample_transform();
    let m = sample_motion(1.0);
    let f = nac_spatial::Force::new(m.ang, m.lin);
    bencher.bench(|| black_box(&x).inv_act_force(black_box(&f)));
}

#[divan::bench]
fn compose_transforms(bencher: divan::Bencher<'_, '_>) {
    let a = sample_transform();
    let b = a.inverse();
    bencher.bench(|| *black_box(&a) * *black_box(&b));
}

#[divan::bench]
fn inertia_transformed(bencher: divan::Bencher<'_, '_>) {
    let x = sample_transform();
    let i = Inertia::from_mass_com_inertia(
        2.4,
        Vec3::new(0.005, 0.0, 0.13),
        Mat3::from_diagonal(&Vec3::new(0.015, 0.015, 0.003)),
    );
    bencher.bench(|| black_box(&i).transformed(black_box(&x)));
}

#[divan::bench]
fn body_regressor_6x10(bencher: divan::Bencher<'_, '_>) {
    let (a, v, w) = (sample_motion(1.0), sample_motion(2.0), sample_motion(3.0));
    bencher.bench(|| body_regressor(black_box(&a), black_box(&v), black_box(&w)));
}

#[divan::bench]
fn body_regressor_transpose_times_vector(bencher: divan::Bencher<'_, '_>) {
    let (a, v, w, r) = (sample_motion(1.0), sample_motion(2.0), sample_motion(3.0), sample_motion(4.0));
    bencher.bench(|| body_regressor_transpose_apply(black_box(&a), black_box(&v), black_box(&w), black_box(&r)));
}

#[divan::bench]
fn body_regressor_factored(bencher: divan::Bencher<'_, '_>) {
    let (a, v, w) = (sample_motion(1.0), sample_motion(2.0), sample_motion(3.0));
    bencher.bench(|| BodyRegressor::new(black_box(&a), black_box(&v), black_box(&w)));
}

#[divan::bench]
fn body_regressor_factored_transpose_times_vector(bencher: divan::Bencher<'_, '_>) {
    let (a, v, w, r) = (sample_motion(1.0), sample_motion(2.0), sample_motion(3.0), sample_motion(4.0));
    let f = BodyRegressor::new(&a, &v, &w);
    bencher.bench(|| black_box(&f).transpose_apply(black_box(&r)));
}

#[divan::bench]
fn inertia_coriolis_factor(bencher: divan::Bencher<'_, '_>) {
    let i = Inertia::from_mass_com_inertia(
        2.4,
        Vec3::new(0.005, 0.0, 0.13),
        Mat3::from_diagonal(&Vec3::new(0.015, 0.015, 0.003)),
    );
    let v = sample_motion(1.0);
    bencher.bench(|| black_box(&i).coriolis_factor(black_box(&v)));
}

#[divan::bench]
fn inertia_coriolis_matrix_6x6(bencher: divan::Bencher<'_, '_>) {
    let i = Inertia::from_mass_com_inertia(
        2.4,
        Vec3::new(0.005, 0.0, 0.13),
        Mat3::from_diagonal(&Vec3::new(0.015, 0.015, 0.003)),
    );
    let v = sample_motion(1.0);
    bencher.bench(|| black_box(&i).coriolis_matrix(black_box(&v)));
}
