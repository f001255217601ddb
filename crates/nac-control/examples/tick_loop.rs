//! Runs many 1 kHz control ticks of the paper's controller on the WAM with
//! one adaptation law, for instruction counts that do not depend on the
//! machine's load (the setting of `benches/control.rs`, `control_tick`):
//!
//! ```sh
//! cargo build --release -p nac-control --example tick_loop
//! valgrind --tool=callgrind target/release/examples/tick_loop natural 10000
//! ```
//!
//! The difference between two counts (say 2000 and 4000 ticks), divided by
//! the difference in ticks, is the cost of one tick.

use nac_control::{Adaptation, AdaptationLaw, AdaptiveController, ControlLaw, Desired, Reference};
use nac_multibody::Model;
use std::hint::black_box;

fn main() {
    let mut args = std::env::args().skip(1);
    let law = args.next().as_deref().and_then(AdaptationLaw::from_name);
    let count = args.next().and_then(|c| c.parse::<usize>().ok());
    let (Some(law), Some(count)) = (law, count) else {
        eprintln!("usage: tick_loop LAW COUNT   (LAW: euclidean, natural, ...)");
        std::process::exit(2);
    };
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/wam7.urdf");
    let mut est = Model::from_urdf_file(path).expect("bundled WAM loads");
    let p: Vec<f64> = est.params().iter().map(|x| x * 1.1).collect();
    est.set_params(&p).expect("10 n parameters");
    let links: Vec<usize> = (0..7).collect();
    let adaptation = Adaptation::new(law, law.paper_inv_gamma(), &est, &links).expect("consistent estimate");
    let mut c = AdaptiveController::new(ControlLaw::paper(), adaptation, est, 1e-3).expect("valid controller");
    let reference = Reference::uniform(7, 0.8, 5.0, 4);
    let mut desired = Desired::zeros(7);
    reference.eval(1.234, &mut desired);
    let q: Vec<f64> = desired.q.iter().map(|x| x + 0.01).collect();
    let qd: Vec<f64> = desired.qd.iter().map(|x| x - 0.02).collect();
    let qdd = vec![0.0; 7];
    let mut sum = 0.0;
    for _ in 0..count {
        sum += c.tick(black_box(&q), black_box(&qd), &qdd, &desired).expect("tick")[0];
    }
    println!("{sum}");
}
