//! Prints reference numbers for the Python tests: the dynamics of a robot
//! (default: the bundled WAM) at a few fixed states, computed by the Rust
//! crates directly (not through the bindings), as JSON on standard output.
//!
//! `cargo run -p nac-multibody --example reference_values [URDF]`
//!
//! The Python tests (`crates/nac-py/tests/test_dynamics.py`) run this
//! program and compare every function of `nac` with its output.

use nac_multibody::{Data, Model};
use nalgebra::DMatrix;
use std::fmt::Write;

/// A JSON list of numbers; `{:?}` prints the shortest text that reads back
/// as the same `f64`.
fn list(x: &[f64]) -> String {
    let items: Vec<String> = x.iter().map(|v| format!("{v:?}")).collect();
    format!("[{}]", items.join(", "))
}

/// A matrix as a JSON list of rows.
fn rows(m: &DMatrix<f64>) -> String {
    let r: Vec<String> = (0..m.nrows()).map(|i| list(&m.row(i).iter().copied().collect::<Vec<_>>())).collect();
    format!("[{}]", r.join(", "))
}

/// A deterministic, non-trivial joint vector for state `s`.
fn state(n: usize, s: usize, scale: f64, phase: f64) -> Vec<f64> {
    (0..n).map(|i| scale * ((1.3 * i as f64 + 0.7 * s as f64 + phase).sin())).collect()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/wam7.urdf").to_string());
    let model = Model::from_urdf_file(&path)?;
    let mut data = Data::new(&model);
    let n = model.nv();
    let mut out = String::from("{\n");
    writeln!(out, "  \"urdf\": {path:?},")?;
    writeln!(out, "  \"params\": {},", list(&model.params()))?;
    out.push_str("  \"states\": [\n");
    let count = 3;
    for s in 0..count {
        let q = state(n, s, 0.9, 0.0);
        let qd = state(n, s, 1.1, 0.4);
        let qdd = state(n, s, 2.0, 1.1);
        let v = state(n, s, 0.8, 2.0);
        let a = state(n, s, 1.5, 2.9);
        let r = state(n, s, 0.3, 0.2);
        let tau_in = state(n, s, 20.0, 0.5);
        let tau = nac_multibody::rnea(&model, &mut data, &q, &qd, &qdd)?.to_vec();
        let g = nac_multibody::gravity_torques(&model, &mut data, &q)?.to_vec();
        let h = nac_multibody::nonlinear_effects(&model, &mut data, &q, &qd)?.to_vec();
        let mass = nac_multibody::crba(&model, &mut data, &q)?.clone();
        let qdd_out = nac_multibody::aba(&model, &mut data, &q, &qd, &tau_in)?.to_vec();
        let c = nac_multibody::coriolis_matrix(&model, &mut data, &q, &qd)?.clone();
        let y = nac_multibody::regressor(&model, &mut data, &q, &qd, &qdd)?.clone();
        let ysl = nac_multibody::slotine_li_regressor(&model, &mut data, &q, &qd, &v, &a)?.clone();
        let mut b = vec![0.0; 10 * n];
        let tau_sl = nac_multibody::slotine_li_with_adjoint(&model, &mut data, &q, &qd, &v, &a, &r, &mut b)?.to_vec();
        let ke = nac_multibody::kinetic_energy(&model, &mut data, &q, &qd)?;
        let pe = nac_multibody::potential_energy(&model, &mut data, &q)?;
        out.push_str("    {\n");
        for (name, x) in [("q", &q), ("qd", &qd), ("qdd", &qdd), ("v", &v), ("a", &a), ("r", &r), ("tau_in", &tau_in)] {
            writeln!(out, "      \"{name}\": {},", list(x))?;
        }
        for (name, x) in [("rnea", &tau), ("gravity", &g), ("nonlinear_effects", &h), ("aba", &qdd_out)] {
            writeln!(out, "      \"{name}\": {},", list(x))?;
        }
        writeln!(out, "      \"slotine_li\": {},", list(&tau_sl))?;
        writeln!(out, "      \"b\": {},", list(&b))?;
        for (name, m) in [("crba", &mass), ("coriolis_matrix", &c), ("regressor", &y), ("slotine_li_regressor", &ysl)] {
            writeln!(out, "      \"{name}\": {},", rows(m))?;
        }
        writeln!(out, "      \"kinetic_energy\": {ke:?},")?;
        writeln!(out, "      \"potential_energy\": {pe:?}")?;
        out.push_str(if s + 1 < count { "    },\n" } else { "    }\n" });
    }
    out.push_str("  ]\n}\n");
    print!("{out}");
    Ok(())
}
