//! Calls one dynamics algorithm on the bundled WAM many times, for
//! instruction counts that do not depend on the machine's load:
//!
//! ```sh
//! cargo build --release -p nac-multibody --example kernel_loop
//! valgrind --tool=callgrind target/release/examples/kernel_loop crba 10000
//! ```
//!
//! The difference between two counts (say 10000 and 20000 calls), divided
//! by the difference in calls, is the cost of one call.

use nac_multibody::{Data, Model};
use std::hint::black_box;

fn main() {
    let mut args = std::env::args().skip(1);
    let (Some(which), Some(count)) = (args.next(), args.next().and_then(|c| c.parse::<usize>().ok())) else {
        eprintln!("usage: kernel_loop crba|gravity|gravity-rnea|rnea|aba|aba4 COUNT");
        std::process::exit(2);
    };
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/wam7.urdf");
    let model = Model::from_urdf_file(path).expect("bundled WAM loads");
    let mut data = Data::new(&model);
    let state = |k: f64| -> Vec<f64> { (0..7).map(|i| (0.37 * (i as f64 + 1.0) * k).sin()).collect() };
    let (q, qd, qdd) = (state(1.0), state(2.0), state(3.0));
    let zero = vec![0.0; 7];
    // `aba4`: the batched ABA, four lanes (trials) per call.
    let batch = nac_multibody::batch::BatchModel::<4>::new(std::slice::from_ref(&model)).expect("one model");
    let mut batch_data = nac_multibody::batch::BatchData::new(&batch);
    let lanes = |x: &[f64]| -> Vec<nac_multibody::batch::Lane<4>> {
        x.iter()
            .enumerate()
            .map(|(i, &v)| nac_multibody::batch::Lane(std::array::from_fn(|l| v + 0.01 * (i + l) as f64)))
            .collect()
    };
    let (q4, qd4, qdd4) = (lanes(&q), lanes(&qd), lanes(&qdd));
    let mut sum = 0.0;
    for _ in 0..count {
        let q = black_box(&q);
        sum += match which.as_str() {
            "crba" => nac_multibody::crba(&model, &mut data, q).unwrap()[(0, 0)],
            "gravity" => nac_multibody::gravity_torques(&model, &mut data, q).unwrap()[0],
            "gravity-rnea" => nac_multibody::rnea(&model, &mut data, q, &zero, &zero).unwrap()[0],
            "rnea" => nac_multibody::rnea(&model, &mut data, q, &qd, &qdd).unwrap()[0],
            "aba" => nac_multibody::aba(&model, &mut data, q, &qd, &qdd).unwrap()[0],
            "aba4" => {
                nac_multibody::batch::aba_batch(&batch, &mut batch_data, black_box(&q4), &qd4, &qdd4).unwrap().0[0].0[3]
            }
            other => {
                eprintln!("unknown algorithm `{other}`");
                std::process::exit(2);
            }
        };
    }
    println!("{sum}");
}
