//! Shared fixtures of the integration tests: models, seeded random states
//! and random physically consistent parameters.
#![allow(dead_code, unreachable_pub)]

use nac_multibody::{Data, JointKind, JointLimits, JointParams, Model, ModelBuilder};
use nac_spatial::{Inertia, Mat3, Se3, Vec3, Vec10, exp_so3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub fn asset(name: &str) -> String {
    format!("{}/../../assets/robots/{name}", env!("CARGO_MANIFEST_DIR"))
}

pub fn wam() -> Model {
    Model::from_urdf_file(asset("wam7.urdf")).expect("bundled WAM loads")
}

pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

pub fn uniform_vec(rng: &mut ChaCha8Rng, n: usize, range: f64) -> Vec<f64> {
    (0..n).map(|_| rng.random_range(-range..range)).collect()
}

pub fn vec3(rng: &mut ChaCha8Rng, range: f64) -> Vec3 {
    Vec3::new(rng.random_range(-range..range), rng.random_range(-range..range), rng.random_range(-range..range))
}

/// A random physically consistent body: mass 0.2..5 kg, centre of mass
/// within 0.3 m, second moments from rotated principal semi-axes.
pub fn random_body(rng: &mut ChaCha8Rng) -> Vec10 {
    let m = rng.random_range(0.2..5.0);
    let c = vec3(rng, 0.3);
    let s = [rng.random_range(0.02..0.3f64), rng.random_range(0.02..0.3f64), rng.random_range(0.02..0.3f64)];
    let r = exp_so3(&vec3(rng, 3.0));
    let sigma = r * Mat3::from_diagonal(&Vec3::new(s[0] * s[0], s[1] * s[1], s[2] * s[2])) * r.transpose() * m;
    let ic = Mat3::identity() * sigma.trace() - sigma;
    Inertia::from_mass_com_inertia(m, c, (ic + ic.transpose()) * 0.5).to_phi()
}

/// Random joint-level parameters: armature 0.01..0.5, viscous 0..2,
/// Coulomb 0..3 on every joint.
pub fn randomize_joint_params(model: &mut Model, rng: &mut ChaCha8Rng) {
    for j in 0..model.nv() {
        let p = JointParams {
            armature: rng.random_range(0.01..0.5),
            viscous: rng.random_range(0.0..2.0),
            coulomb: rng.random_range(0.0..3.0),
        };
        model.set_joint_params(j, p).unwrap();
    }
}

/// Sets every joint's armature and friction to zero.
pub fn clear_joint_params(model: &mut Model) {
    for j in 0..model.nv() {
        model.set_joint_params(j, JointParams::ZERO).unwrap();
    }
}

/// Replaces every body's parameters by random consistent ones.
pub fn randomize_params(model: &mut Model, rng: &mut ChaCha8Rng) {
    for i in 0..model.nv() {
        let phi = random_body(rng);
        model.set_link_params(i, &phi);
    }
}

/// A branched tree with prismatic joints and general (unaligned) axes:
///
/// ```text
/// base - 0 (revolute z) -+- 1 (prismatic, tilted) - 3 (revolute x)
///                        +- 2 (revolute, general axis) - 4 (prismatic y) - 5 (revolute, -y)
/// ```
pub fn branched(seed: u64) -> Model {
    let mut r = rng(seed);
    let mut b = ModelBuilder::new("branched");
    let spec: [(Option<usize>, JointKind, Vec3); 6] = [
        (None, JointKind::Revolute, Vec3::z()),
        (Some(0), JointKind::Prismatic, Vec3::new(0.3, -0.2, 1.0)),
        (Some(0), JointKind::Revolute, Vec3::new(1.0, 2.0, -0.5)),
        (Some(1), JointKind::Revolute, Vec3::x()),
        (Some(2), JointKind::Prismatic, Vec3::y()),
        (Some(4), JointKind::Revolute, -Vec3::y()),
    ];
    for (k, (parent, kind, axis)) in spec.into_iter().enumerate() {
        let placement = Se3::new(exp_so3(&vec3(&mut r, 1.5)), vec3(&mut r, 0.4));
        let phi = random_body(&mut r);
        b.add_body(format!("body{k}"), parent, format!("joint{k}"), kind, axis, placement, JointLimits::NONE, phi)
            .unwrap();
    }
    b.add_frame("tip", Some(5), Se3::from_translation(Vec3::new(0.1, 0.0, 0.2))).unwrap();
    b.build(true).unwrap()
}

/// A tree of revolute joints about `+-z` behind placements turned about `x`
/// by every multiple of `pi/2` (the batched kernels' split transform), with
/// and without translations, branched at body 1.
pub fn quarter_turned(seed: u64) -> Model {
    let mut r = rng(seed);
    let mut b = ModelBuilder::new("quarter-turned");
    let half_pi = std::f64::consts::FRAC_PI_2;
    let spec: [(Option<usize>, f64, f64, bool); 7] = [
        (None, 0.0, 1.0, true),
        (Some(0), -half_pi, 1.0, false),
        (Some(1), half_pi, -1.0, true),
        (Some(2), 2.0 * half_pi, 1.0, false),
        (Some(1), -2.0 * half_pi, 1.0, true),
        (Some(4), 0.0, -1.0, false),
        (Some(5), 3.0 * half_pi, 1.0, true),
    ];
    for (k, (parent, roll, sign, moved)) in spec.into_iter().enumerate() {
        let trans = if moved { vec3(&mut r, 0.4) } else { Vec3::zeros() };
        let placement = Se3::new(nac_spatial::rotation_from_rpy(&Vec3::new(roll, 0.0, 0.0)), trans);
        let phi = random_body(&mut r);
        let axis = Vec3::z() * sign;
        b.add_body(
            format!("body{k}"),
            parent,
            format!("joint{k}"),
            JointKind::Revolute,
            axis,
            placement,
            JointLimits::NONE,
            phi,
        )
        .unwrap();
    }
    b.build(true).unwrap()
}

/// The models most tests run on.
pub fn test_models() -> Vec<(&'static str, Model)> {
    vec![
        ("wam", wam()),
        ("branched", branched(7)),
        ("planar2", Model::from_urdf_file(asset("planar2.urdf")).unwrap()),
        ("panda", Model::from_urdf_file(asset("panda.urdf")).unwrap()),
        ("ur5", Model::from_urdf_file(asset("ur5.urdf")).unwrap()),
        ("quarter-turned", quarter_turned(11)),
    ]
}

pub fn data(model: &Model) -> Data {
    Data::new(model)
}

/// Max absolute difference of two slices.
pub fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

pub fn max_abs(a: &[f64]) -> f64 {
    a.iter().map(|x| x.abs()).fold(0.0, f64::max)
}
