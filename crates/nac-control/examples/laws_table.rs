//! One WAM trial per adaptation law at sigma = 0.4 (the paper's largest
//! noise), with the paper's settings: Slotine-Li with Remark 1's gains,
//! lambda = 10, amplitude 0.8 rad, period 5 s, 4 rounds, 10 kHz plant, 1 kHz
//! control. Prints RMS error, fraction of time inconsistent, final divergence
//! and wall time.
//!
//! `cargo run --release -p nac-control --example laws_table [-- SEED]`

use nac_control::{
    Adaptation, AdaptationLaw, AdaptiveController, ControlLaw, Plant, Reference, SimConfig, perturbed_estimate,
    simulate,
};
use nac_multibody::Model;
use rand::SeedableRng;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let seed: u64 = std::env::args().nth(1).map(|s| s.parse()).transpose()?.unwrap_or(1);
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/wam7.urdf");
    let truth = Model::from_urdf_file(path)?;
    let links: Vec<usize> = (0..truth.nv()).collect();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let (estimate, redraws) = perturbed_estimate(&truth, &links, 0.4, &mut rng);
    let reference = Reference::uniform(truth.nv(), 0.8, 5.0, 4);
    let config = SimConfig::default();
    println!(
        "WAM 7-DOF, sigma = 0.4 (seed {seed}, {redraws} redraws), A = 0.8 rad, T = 5 s, 4 rounds, {} at {} Hz",
        config.integrator.name(),
        config.plant_rate
    );
    println!(
        "{:<24} {:>9} {:>12} {:>14} {:>16} {:>9}",
        "law", "1/gamma", "RMS (deg)", "last rd (deg)", "inconsistent (%)", "wall (s)"
    );
    let laws = AdaptationLaw::ALL;
    for law in laws {
        let adaptation = Adaptation::new(law, law.paper_inv_gamma(), &estimate, &links)?;
        let mut controller =
            AdaptiveController::new(ControlLaw::paper(), adaptation, estimate.clone(), 1.0 / config.control_rate)?;
        let mut plant = Plant::new(truth.clone(), config.integrator);
        let out = simulate(&mut plant, &mut controller, &reference, &config)?;
        let m = &out.metrics;
        let status =
            if out.termination.diverged() { format!("  DIVERGED: {:?}", out.termination) } else { String::new() };
        println!(
            "{:<24} {:>9.1e} {:>12.4} {:>14.4} {:>16.1} {:>9.2}{status}",
            law.name(),
            law.paper_inv_gamma(),
            m.rms_deg,
            m.rms_last_round_deg,
            100.0 * m.frac_inconsistent,
            out.wall_seconds
        );
        println!("{:<24} final divergence to truth: {:.4e}", "", m.final_divergence);
    }
    Ok(())
}
