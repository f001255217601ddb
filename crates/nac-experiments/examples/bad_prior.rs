//! Does composite adaptation remove the Ellipsoid1 weakness of the direct
//! natural law (paper sec. V-B)? The Fig. 3 setting (last link adapted,
//! payloads of Fig. 3) with the paper's 1 kg sphere guess and a farther one,
//! direct and composite laws, RMS per round. A measurement, not part of the
//! `reproduce` study:
//!
//! `cargo run --release -p nac-experiments --example bad_prior`

use nac_control::{Adaptation, AdaptationLaw, AdaptiveController, NaturalStep, Plant, Reference, SimConfig, simulate};
use nac_experiments::{PayloadSpec, ShapeSpec, paper};
use nac_multibody::Model;

fn main() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/wam7.urdf");
    let robot = Model::from_urdf_file(root).unwrap();
    let frame = "tool_plate_link";
    let (paper_guess, payloads) = paper::fig3_payloads();
    let far_guess = PayloadSpec {
        name: "far".into(),
        mass: 0.3,
        shape: ShapeSpec::Sphere { radius: 0.05 },
        center: paper_guess.center,
        rpy: [0.0; 3],
    };
    let reference = Reference::uniform(7, 0.8, 5.0, 20);
    let cfg = SimConfig::default();
    let last = robot.nv() - 1;
    let laws: Vec<(&str, AdaptationLaw, f64)> = vec![
        ("natural", AdaptationLaw::Natural(NaturalStep::Euler), 0.0),
        ("composite-natural k=0.01", AdaptationLaw::Natural(NaturalStep::Euler), 0.01),
        ("composite-natural k=0.1", AdaptationLaw::Natural(NaturalStep::Euler), 0.1),
        ("composite-natural k=1", AdaptationLaw::Natural(NaturalStep::Euler), 1.0),
        ("euclidean", AdaptationLaw::Euclidean, 0.0),
        ("composite-euclidean k=0.1", AdaptationLaw::Euclidean, 0.1),
        ("composite-euclidean k=1", AdaptationLaw::Euclidean, 1.0),
    ];
    println!("| guess | payload | law | RMS round 1 | round 2 | round 5 | round 20 | inconsistent | final D |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for guess in [&paper_guess, &far_guess] {
        for p in &payloads {
            let mut truth = robot.clone();
            p.to_payload(frame).attach_to(&mut truth).unwrap();
            let mut est = robot.clone();
            guess.to_payload(frame).attach_to(&mut est).unwrap();
            for (name, law, kappa) in &laws {
                let a = Adaptation::new(*law, law.paper_inv_gamma(), &est, &[last]).unwrap();
                let mut c = AdaptiveController::new(nac_control::ControlLaw::paper(), a, est.clone(), 1e-3).unwrap();
                if *kappa > 0.0 {
                    c = c.with_composite(*kappa, 20.0).unwrap();
                }
                let mut plant = Plant::new(truth.clone(), cfg.integrator);
                let out = simulate(&mut plant, &mut c, &reference, &cfg).unwrap();
                let r = |k: usize| out.rounds.get(k - 1).map_or(f64::NAN, |m| m.rms_deg);
                println!(
                    "| {} | {} | {name} | {:.4} | {:.4} | {:.4} | {:.4} | {:.3} | {:.3e} |{}",
                    guess.name,
                    p.name,
                    r(1),
                    r(2),
                    r(5),
                    r(20),
                    out.metrics.frac_inconsistent,
                    out.metrics.final_divergence,
                    if out.termination == nac_control::Termination::Completed { "" } else { " diverged" }
                );
            }
        }
    }
}
