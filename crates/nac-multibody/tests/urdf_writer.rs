//! Writing a model as URDF and loading it back gives the same mechanism.

mod common;

use common::*;
use nac_multibody::*;

fn round_trip(model: &Model) -> Model {
    let text = model.to_urdf_string().unwrap();
    Model::from_urdf_str(&text, &UrdfOptions::default()).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

#[test]
fn written_urdf_loads_back_with_the_same_parameters_and_dynamics() {
    for (name, original) in test_models() {
        let mut r = rng(0xF00D);
        let mut model = original.clone();
        for trial in 0..4 {
            if trial > 0 {
                randomize_params(&mut model, &mut r);
            }
            let back = round_trip(&model);
            assert_eq!(back.nv(), model.nv(), "{name}");
            // The loader may number the bodies of a branched tree in another
            // topological order: match them by name.
            let order: Vec<usize> = (0..model.nv()).map(|i| back.body_index(model.body_name(i)).unwrap()).collect();
            for i in 0..model.nv() {
                let k = order[i];
                assert_eq!(back.joint(k).name, model.joint(i).name);
                assert_eq!(back.joint(k).kind, model.joint(i).kind);
                assert_eq!(back.parent(k), model.parent(i).map(|p| order[p]));
                let (a, b) = (back.link_params(k), model.link_params(i));
                assert!((a - b).norm() <= 1e-12 * b.norm(), "{name} body {i}: {a:?} vs {b:?}");
                let (pa, pb) = (back.joint_params(k), model.joint_params(i));
                assert!((pa.viscous - pb.viscous).abs() < 1e-15 && (pa.coulomb - pb.coulomb).abs() < 1e-15);
            }
            let n = model.nv();
            let (q, qd, qdd) = (uniform_vec(&mut r, n, 3.0), uniform_vec(&mut r, n, 2.0), uniform_vec(&mut r, n, 2.0));
            let mut d1 = Data::new(&model);
            let mut d2 = Data::new(&back);
            let permute = |v: &[f64]| {
                let mut out = vec![0.0; n];
                for i in 0..n {
                    out[order[i]] = v[i];
                }
                out
            };
            let t1 = permute(rnea(&model, &mut d1, &q, &qd, &qdd).unwrap());
            let t2 = rnea(&back, &mut d2, &permute(&q), &permute(&qd), &permute(&qdd)).unwrap().to_vec();
            assert!(max_diff(&t1, &t2) < 1e-10 * (1.0 + max_abs(&t1)), "{name}: {t1:?} vs {t2:?}");
            for f in model.frames() {
                let g = back.frame(&f.name).unwrap_or_else(|| panic!("{name}: frame {} lost", f.name));
                assert_eq!(g.body, f.body.map(|b| order[b]));
                assert!((g.placement.to_homogeneous() - f.placement.to_homogeneous()).norm() < 1e-12);
            }
        }
    }
}

#[test]
fn a_massless_body_cannot_be_written() {
    let mut model = wam();
    model.set_link_params(3, &nac_spatial::Vec10::zeros());
    let err = model.to_urdf_string().unwrap_err();
    assert!(err.to_string().contains(model.body_name(3)), "{err}");
}
