//! Monte Carlo execution speed: 20 000 trials of a 200-step path of a 4-link arm, per noise
//! model (the target: under 1 s on the project machine).
//!
//! ```text
//! cargo bench --bench uncertainty
//! ```

use std::hint::black_box;
use std::time::Duration;

use covplan::kinematics::{Covariance, Joints, PlanarArm};
use covplan::uncertainty::{NoiseModel, simulate};
use criterion::{Criterion, criterion_group, criterion_main};

fn benches(c: &mut Criterion) {
    let arm = PlanarArm::new([1.0; 4]).expect("arm");
    let sigma = Covariance::from_std_devs([1.0, 0.5, 0.25, 0.125]).expect("sigma");
    // 200 steps: the base sweeps 2 rad while the elbow bends.
    let path: Vec<Joints<4>> = (0..=200)
        .map(|i| {
            let t = f64::from(i) / 200.0;
            Joints::from([2.0 * t, 0.8 + 0.4 * t, 0.5, 0.3 - 0.2 * t])
        })
        .collect();
    let mut group = c.benchmark_group("montecarlo-20000x200");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(5));
    for model in [
        NoiseModel::RateIndependent { kappa: 1e-6 },
        NoiseModel::JointGain {
            kappa: 1e-6,
            ticks: 200,
        },
        NoiseModel::TravelDiffusion { kappa: 1e-6 },
        NoiseModel::Jitter {
            kappa: 1e-6,
            ticks: 200,
        },
    ] {
        group.bench_function(model.letter().to_string(), |b| {
            b.iter(|| black_box(simulate(&arm, &sigma, &path, model, 20_000, 1).expect("run")));
        });
    }
    group.finish();
}

criterion_group!(uncertainty, benches);
criterion_main!(uncertainty);
