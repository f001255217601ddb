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
        eprintln!("usage: kernel_loop crba|gravity|gravity-rnea|rnea|aba COUNT");
        std::process::exit(2);
    };
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/wam7.urdf");
    let model = Model::from_urdf_file(path).expect("bundled WAM loads");
    let mut data = Data::new(&model);
    let state = |k: f64| -> Vec<f64> { (0..7).map(|i| (0.37 * (i as f64 + 1.0) * k).sin()).collect() };
    let (q, qd, qdd) = (state(1.0), state(2.0), state(3.0));
    let zero = vec![0.0; 7];
    let mut sum = 0.0;
    for _ in 0..count {
        let q = black_box(&q);
        sum += match which.as_str() {
            "crba" => nac_multibody::crba(&model, &mut data, q).unwrap()[(0, 0)],
            "gravity" => nac_multibody::gravity_torques(&model, &mut data, q).unwrap()[0],
            "gravity-rnea" => nac_multibody::rnea(&model, &mut data, q, &zero, &zero).unwrap()[0],
            "rnea" => nac_multibody::rnea(&model, &mut data, q, &qd, &qdd).unwrap()[0],
            "aba" => nac_multibody::aba(&model, &mut data, q, &qd, &qdd).unwrap()[0],
            other => {
                eprintln!("unknown algorithm `{other}`");
                std::process::exit(2);
            }
        };
    }
    println!("{sum}");
}
