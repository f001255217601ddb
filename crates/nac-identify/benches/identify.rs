//! Benchmarks of identification on the WAM (`cargo bench -p nac-identify`):
//! building the stacked system from 10 000 samples, and the whole
//! identification (system, normal equations, Newton) from them, with the
//! accelerations (100 Hz) and in the filtered form (1 kHz, held torques).

use divan::black_box;
use nac_identify::{Dataset, IdentifyOptions, Samples, TorqueForm, identify};
use nac_multibody::{Data, Model, SignFunction, rnea};
use nac_spd::Vec10;

fn main() {
    divan::main();
}

const SAMPLES: usize = 10_000;
const LINKS: [usize; 7] = [0, 1, 2, 3, 4, 5, 6];
const SIGN: SignFunction = SignFunction::Tanh { velocity_scale: 0.05 };

fn wam() -> Model {
    Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/wam7.urdf")).unwrap()
}

/// 10 000 samples every `dt` of a sum of sines, torques by RNEA.
fn samples(truth: &Model, dt: f64) -> Samples {
    let n = truth.nv();
    let mut data = Data::new(truth);
    let mut s = Samples { n, qdd: Some(Vec::new()), ..Samples::default() };
    for k in 0..SAMPLES {
        let t = k as f64 * dt;
        let mut q = vec![0.0; n];
        let mut qd = vec![0.0; n];
        let mut qdd = vec![0.0; n];
        for j in 0..n {
            for (m, mult) in [1.0, 2.3, 3.7].iter().enumerate() {
                let w = 0.9 * mult * (1.0 + 0.11 * j as f64);
                let (a, p) = (0.6 / (1.0 + m as f64), 0.7 * j as f64 + 1.3 * m as f64);
                q[j] += a * (w * t + p).sin();
                qd[j] += a * w * (w * t + p).cos();
                qdd[j] -= a * w * w * (w * t + p).sin();
            }
        }
        let tau = rnea(truth, &mut data, &q, &qd, &qdd).unwrap();
        s.t.push(t);
        s.q.extend(&q);
        s.qd.extend(&qd);
        s.qdd.as_mut().unwrap().extend(&qdd);
        s.tau.extend(tau);
    }
    s
}

/// `s` for the filtered form: no accelerations, and each torque held over
/// its interval (the mean of its two ends), as the filter's zero-order hold
/// assumes (with continuous torques the filtered identity does not hold and
/// the problem timed would be a misspecified one).
fn held(mut s: Samples) -> Samples {
    s.qdd = None;
    let n = s.n;
    let tau = s.tau.clone();
    for k in 0..SAMPLES - 1 {
        for j in 0..n {
            s.tau[k * n + j] = 0.5 * (tau[k * n + j] + tau[(k + 1) * n + j]);
        }
    }
    s
}

fn prior(truth: &Model) -> Vec<Vec10> {
    (0..truth.nv()).map(|i| truth.link_params(i).map(|x| x * 1.2)).collect()
}

#[divan::bench(sample_count = 5, sample_size = 1)]
fn build_system_10k_samples(bencher: divan::Bencher<'_, '_>) {
    let truth = wam();
    let s = samples(&truth, 0.01);
    bencher.bench_local(|| {
        Dataset::new(&truth, black_box(&s), &LINKS, TorqueForm::Acceleration, None, SIGN).unwrap().rows()
    });
}

#[divan::bench(sample_count = 5, sample_size = 1)]
fn identify_10k_samples(bencher: divan::Bencher<'_, '_>) {
    let truth = wam();
    let s = samples(&truth, 0.01);
    let p = prior(&truth);
    bencher.bench_local(|| {
        let data = Dataset::new(&truth, black_box(&s), &LINKS, TorqueForm::Acceleration, None, SIGN).unwrap();
        identify(&truth, &data, &p, &IdentifyOptions::default()).unwrap().newton.iterations
    });
}

#[divan::bench(sample_count = 5, sample_size = 1)]
fn identify_10k_samples_filtered(bencher: divan::Bencher<'_, '_>) {
    let truth = wam();
    let s = held(samples(&truth, 1e-3));
    let p = prior(&truth);
    bencher.bench_local(|| {
        let form = TorqueForm::Filtered { bandwidth: 20.0 };
        let data = Dataset::new(&truth, black_box(&s), &LINKS, form, None, SIGN).unwrap();
        identify(&truth, &data, &p, &IdentifyOptions::default()).unwrap().newton.iterations
    });
}
