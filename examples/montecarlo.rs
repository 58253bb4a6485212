//! Does the covariant path leave the end effector less uncertain? Monte Carlo execution of the
//! paths of the paper's scenarios under the four noise models, each against Euclidean A\*'s:
//! Covariant A\*, Euclidean A\* with seeded IK, and the joint-space planner's motion; ratios
//! with 95 % bootstrap intervals, and the scatter of arm 1's final errors.
//!
//! ```text
//! cargo run --release --example montecarlo                 # 20 000 trials, figure into out/
//! cargo run --release --example montecarlo -- --trials 2000 --no-figures
//! ```
//!
//! Every path starts from the same configuration; κ is set per model so that the Euclidean
//! path's predicted RMS position error is 1 cm (the small-noise regime); G and A use 200 ticks,
//! S ticks of at most 0.01 rad a joint.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Parser;
use covplan::kinematics::Joints;
use covplan::paper::{Planner, Scenario, compare};
use covplan::render::{Cloud, scatter_figure};
use covplan::uncertainty::{
    NoiseModel, PathComparison, Ratio, compare_paths, joint_path, predicted_covariance,
};
use indicatif::{ProgressBar, ProgressStyle};
use nalgebra::Matrix2;

/// Monte Carlo validation of the paper's uncertainty claim.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Args {
    /// Trials per path and model.
    #[arg(long, default_value_t = 20_000)]
    trials: usize,
    /// Bootstrap resamples per ratio.
    #[arg(long, default_value_t = 1000)]
    resamples: usize,
    /// Seed of every random stream.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Directory for the figure (SVG).
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Skip the figure.
    #[arg(long)]
    no_figures: bool,
}

/// The paths run against Euclidean A\*'s, by label.
const COMPARED: [&str; 3] = ["Covariant A*", "Euclidean A* (seeded IK)", "joint space"];

const MODELS: [NoiseModel; 5] = [
    NoiseModel::RateIndependent { kappa: 1.0 },
    NoiseModel::JointGain {
        kappa: 1.0,
        ticks: 200,
    },
    NoiseModel::TravelDiffusion { kappa: 1.0 },
    NoiseModel::SpeedLimited {
        kappa: 1.0,
        tick: 0.01,
    },
    NoiseModel::Jitter {
        kappa: 1.0,
        ticks: 200,
    },
];

fn main() -> ExitCode {
    let args = Args::parse();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error}");
            ExitCode::FAILURE
        }
    }
}

fn run(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let started = Instant::now();
    println!(
        "{} trials per path and model, {} bootstrap resamples, seed {}\n",
        args.trials, args.resamples, args.seed
    );
    println!(
        "| scenario | model | path | path / Euclidean position trace [95 % CI] | heading variance [95 % CI] | final position trace of `J_f Σ J_fᵀ` (m²), path, Euclidean | final heading variance (rad²), path, Euclidean | simulated / predicted trace, path, Euclidean |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let progress = ProgressBar::new((5 * MODELS.len() * COMPARED.len()) as u64).with_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} comparisons, {elapsed} (ETA {eta})")?,
    );
    for limited in [false, true] {
        let arm1 = report(&Scenario::arm1(limited)?, args, &progress)?;
        if !limited && !args.no_figures {
            draw(&arm1, args)?;
        }
        report(&Scenario::arm2(limited)?, args, &progress)?;
    }
    report(&Scenario::three_link()?, args, &progress)?;
    progress.finish_and_clear();
    println!("\nrun time: {:.1} s", started.elapsed().as_secs_f64());
    Ok(())
}

fn interval(ratio: &Ratio) -> String {
    format!("{:.3} [{:.3}, {:.3}]", ratio.value, ratio.low, ratio.high)
}

/// Compares each of the scenario's paths in [`COMPARED`] with the Euclidean path under every
/// model; returns Covariant A\*'s comparison under model R for the figure.
fn report<const N: usize>(
    scenario: &Scenario<N>,
    args: &Args,
    progress: &ProgressBar,
) -> Result<PathComparison, Box<dyn std::error::Error>> {
    let comparison = compare(scenario)?;
    let (lattice, _) = scenario.lattice()?;
    let path = |wanted: Planner| -> Result<Vec<Joints<N>>, Box<dyn std::error::Error>> {
        let (_, plan, _) = comparison
            .results
            .iter()
            .find(|(planner, ..)| *planner == wanted)
            .ok_or("planner missing from the comparison")?;
        Ok(joint_path(plan, &lattice)?)
    };
    let euclidean = path(Planner::Euclidean)?;
    let compared = [
        path(Planner::Covariant)?,
        path(Planner::EuclideanSeeded)?,
        comparison.joint_space.joints.clone(),
    ];
    let mut first = None;
    for model in MODELS {
        let unit = predicted_covariance(&scenario.arm, &scenario.sigma, &euclidean, model)?;
        let model = model.with_kappa(1e-4 / (unit[(0, 0)] + unit[(1, 1)]));
        for (label, joints) in COMPARED.iter().zip(&compared) {
            let result = compare_paths(
                &scenario.arm,
                &scenario.sigma,
                joints,
                &euclidean,
                model,
                args.trials,
                args.resamples,
                args.seed,
            )?;
            progress.inc(1);
            row(scenario.name, model, label, &result, progress);
            first.get_or_insert(result);
        }
    }
    first.ok_or_else(|| "no model".into())
}

/// One line of the table.
fn row(
    scenario: &str,
    model: NoiseModel,
    label: &str,
    result: &PathComparison,
    progress: &ProgressBar,
) {
    progress.suspend(|| {
        println!(
            "| {} | {} | {label} | {} | {} | {:.3}, {:.3} | {:.3}, {:.3} | {:.3}, {:.3} |",
            scenario,
            model.letter(),
            interval(&result.position_trace),
            interval(&result.heading_variance),
            result.final_spread[0].position_trace,
            result.final_spread[1].position_trace,
            result.final_spread[0].heading_variance,
            result.final_spread[1].heading_variance,
            result.a.simulated.position_trace() / result.a.predicted.position_trace(),
            result.b.simulated.position_trace() / result.b.predicted.position_trace()
        );
    });
}

/// The final end-effector errors of both paths under model R, with their covariance ellipses.
fn draw(comparison: &PathComparison, args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all(&args.out)?;
    let cloud = |label: &str, colour, run: &covplan::uncertainty::Simulation| {
        let c = run.simulated.covariance;
        Cloud {
            label: format!("{label}: trace {:.2} cm²", (c[(0, 0)] + c[(1, 1)]) * 1e4),
            colour,
            points: run.errors.iter().take(4000).map(|e| [e[0], e[1]]).collect(),
            covariance: Matrix2::new(c[(0, 0)], c[(0, 1)], c[(1, 0)], c[(1, 1)]),
        }
    };
    let clouds = [
        cloud("Covariant A*", (200, 30, 30), &comparison.a),
        cloud("Euclidean A*", (30, 80, 200), &comparison.b),
    ];
    scatter_figure(
        &args.out.join("montecarlo-arm1.svg"),
        "Arm 1, model R: final end-effector error (m), 1σ ellipses",
        ("Δx (m)", "Δy (m)"),
        0.035,
        &clouds,
    )?;
    Ok(())
}
