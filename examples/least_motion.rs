//! How tightly `PlanarArm::least_motion` certifies the bound, by number of links: random arms,
//! diagonal Σ, starts and goals (seeded), each solved without and with the certificate.
//!
//! ```text
//! cargo run --release --example least_motion [-- --queries 20 --gap 1e-6]
//! ```
//!
//! Prints a Markdown table: the boxes the branch and bound split, the relative gap
//! `1 − lower / length` it proved, the queries where it found a shorter motion than the grid
//! and compass search, and the time without and with the certificate.

use std::f64::consts::PI;
use std::time::Instant;

use clap::Parser;
use covplan::kinematics::{Covariance, Joints, MOST_BOXES, PlanarArm};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

#[derive(Parser)]
#[command(about = "How tightly the least motion's lower bound is certified, by number of links")]
struct Args {
    /// Random queries per arm size.
    #[arg(long, default_value_t = 20)]
    queries: usize,
    /// The relative gap asked for.
    #[arg(long, default_value_t = 1e-6)]
    gap: f64,
}

/// One row of the table: the means and worst cases over the queries of one arm size.
fn row<const N: usize>(rng: &mut StdRng, args: &Args) -> Result<String, String> {
    let (mut boxes, mut worst_boxes, mut gaps, mut worst_gap) = (0.0, 0, 0.0, 0.0_f64);
    let (mut plain, mut certified, mut shorter) = (0.0, 0.0, 0);
    for _ in 0..args.queries {
        let arm = PlanarArm::new(std::array::from_fn(|_| rng.random_range(0.3..1.2)))
            .map_err(|e| e.to_string())?;
        let sigma = Covariance::diagonal(std::array::from_fn(|_| rng.random_range(0.2..1.5)))
            .map_err(|e| e.to_string())?;
        let start = Joints::<N>::from(std::array::from_fn(|_| rng.random_range(-PI..PI)));
        let goal = arm.pose(&Joints::from(std::array::from_fn(|_| {
            rng.random_range(-PI..PI)
        })));
        let clock = Instant::now();
        let found = arm
            .least_motion_within(&sigma, &start, &goal, f64::INFINITY)
            .map_err(|e| e.to_string())?;
        plain += clock.elapsed().as_secs_f64();
        let clock = Instant::now();
        let least = arm
            .least_motion_within(&sigma, &start, &goal, args.gap)
            .map_err(|e| e.to_string())?;
        certified += clock.elapsed().as_secs_f64();
        shorter += usize::from(least.length < found.length - 1e-12);
        let gap = 1.0 - least.lower / least.length;
        boxes += least.boxes as f64;
        worst_boxes = worst_boxes.max(least.boxes);
        gaps += gap;
        worst_gap = worst_gap.max(gap);
    }
    let n = args.queries as f64;
    Ok(format!(
        "| {N} | {} | {:.0} | {worst_boxes} | {:.1e} | {worst_gap:.1e} | {shorter} | {:.1} | {:.1} |",
        N - 3,
        boxes / n,
        gaps / n,
        1e3 * plain / n,
        1e3 * certified / n
    ))
}

fn main() -> Result<(), String> {
    let args = Args::parse();
    if args.queries == 0 {
        return Err("--queries must be at least 1".into());
    }
    let mut rng = StdRng::seed_from_u64(7);
    println!(
        "gap asked for: {:e}; budget: {MOST_BOXES} boxes\n",
        args.gap
    );
    println!(
        "| links | free joints | boxes (mean) | boxes (worst) | gap proved (mean) | gap proved (worst) | shorter than the grid's | ms without certificate | ms with |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    println!("{}", row::<4>(&mut rng, &args)?);
    println!("{}", row::<5>(&mut rng, &args)?);
    println!("{}", row::<6>(&mut rng, &args)?);
    Ok(())
}
