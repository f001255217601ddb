//! Benchmarks of the SPD-manifold kernels (`cargo bench -p nac-spd`).

use divan::black_box;
use nac_spd::update::{NaturalStep, euler_step, exact_inverse_step, retraction_step};
use nac_spd::{Mat4, Vec10, adjoint, bregman_divergence, consistency, natural_gradient_params, pseudo_inertia};

fn main() {
    divan::main();
}

/// The WAM forearm (AC-02 set) about its joint frame, roughly.
fn link_params() -> Vec10 {
    let m = 2.40016804;
    let c = nac_spatial::Vec3::new(-0.04001488, -0.13271662, -0.00022942);
    let ic = nac_spatial::Mat3::new(
        0.01491672, 0.00150604, 0.00001741, 0.00150604, 0.00294463, 0.00002109, 0.00001741, 0.00002109, 0.01482922,
    );
    nac_spatial::Inertia::from_mass_com_inertia(m, c, ic).to_phi()
}

fn gradient() -> Mat4 {
    adjoint(&Vec10::from([0.3, -0.1, 0.2, 0.05, 0.01, -0.02, 0.03, 0.004, -0.002, 0.001]))
}

#[divan::bench]
fn bregman_divergence_4x4(bencher: divan::Bencher<'_, '_>) {
    let p = pseudo_inertia(&link_params());
    let q = pseudo_inertia(&(link_params() * 1.1));
    bencher.bench(|| bregman_divergence(black_box(&p), black_box(&q)).unwrap());
}

#[divan::bench]
fn consistency_eigenvalues(bencher: divan::Bencher<'_, '_>) {
    let phi = link_params();
    bencher.bench(|| consistency(black_box(&phi)));
}

#[divan::bench]
fn natural_gradient_vector_form(bencher: divan::Bencher<'_, '_>) {
    let phi = link_params();
    let b = Vec10::from([0.3, -0.1, 0.2, 0.05, 0.01, -0.02, 0.03, 0.004, -0.002, 0.001]);
    bencher.bench(|| natural_gradient_params(black_box(&phi), black_box(&b)));
}

#[divan::bench(args = NaturalStep::ALL)]
fn natural_step_one_link(bencher: divan::Bencher<'_, '_>, step: NaturalStep) {
    let p = pseudo_inertia(&link_params());
    let b = gradient();
    let h = 1e-3;
    match step {
        NaturalStep::Euler => bencher.bench(|| euler_step(black_box(&p), black_box(&b), h)),
        NaturalStep::ExactInverse => bencher.bench(|| exact_inverse_step(black_box(&p), black_box(&b), h).unwrap()),
        NaturalStep::Retraction => bencher.bench(|| retraction_step(black_box(&p), black_box(&b), h).unwrap()),
    }
}
