//! Incremental replanning with LPA\*: cells on the path are blocked one after another, and each
//! time LPA\* repairs its path while a fresh A\* searches again; the table compares their work.
//!
//! ```text
//! cargo run --release --example replan -- [--size N] [--blocks K]
//! ```
//!
//! On an `N × N` 8-connected grid (default 1000) from `(0, N/2)` to `(N−1, N/2)`, two terrains:
//! `uniform` (every cell costs 1) and `varied` (a multiplier in [1, 2) from a fixed hash of the
//! cell). For each, the cells at 90 %, 70 %, 50 %, 30 % and 10 % of the current path are blocked
//! in turn (the first `K`, default 5): the repairs start near the goal, where a forward search
//! has least to redo. Each line checks that both searches cost the same.

use std::process::ExitCode;
use std::time::Instant;

use covplan::lattice::{Grid, GridDistance, Neighbourhood};
use covplan::search::{AStar, GoalState, Lpa};

const FRACTIONS: [f64; 5] = [0.9, 0.7, 0.5, 0.3, 0.1];

fn main() -> ExitCode {
    let mut size = 1000_u32;
    let mut blocks = FRACTIONS.len();
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let value = args.next().and_then(|v| v.parse::<u32>().ok());
        match (arg.as_str(), value) {
            ("--size", Some(n)) if n >= 3 => size = n,
            ("--blocks", Some(k)) if (1..=FRACTIONS.len() as u32).contains(&k) => {
                blocks = k as usize;
            }
            _ => {
                eprintln!(
                    "usage: replan [--size N (at least 3)] [--blocks K (1 to 5)]; got `{arg}`"
                );
                return ExitCode::from(2);
            }
        }
    }
    println!(
        "| terrain | blocked at | LPA* expansions | A* expansions | ratio | LPA* ms | A* ms | time ratio |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for terrain in ["uniform", "varied"] {
        if let Err(error) = run(size, blocks, terrain) {
            eprintln!("replan: {error}");
            return ExitCode::FAILURE;
        }
    }
    ExitCode::SUCCESS
}

fn run(size: u32, blocks: usize, terrain: &str) -> Result<(), Box<dyn std::error::Error>> {
    let mut grid = Grid::new([size, size], Neighbourhood::Full)?;
    if terrain == "varied" {
        grid = grid.with_hashed_multipliers(7, 1.0..2.0)?;
    }
    let start = grid.cell([0, size / 2]).ok_or("no start cell")?;
    let goal = grid.cell([size - 1, size / 2]).ok_or("no goal cell")?;
    let mut lpa = Lpa::new(&grid, start, goal)?;
    let clock = Instant::now();
    let first = lpa.search(&grid, grid.metric(), GridDistance::new(&grid, goal))?;
    let first_ms = clock.elapsed().as_secs_f64() * 1e3;
    let (fresh, fresh_ms) = astar(&grid, start, goal)?;
    check(first.cost, fresh.cost)?;
    row(
        terrain,
        "(first search)",
        first.stats.expansions,
        fresh.stats.expansions,
        first_ms,
        fresh_ms,
    );
    let mut path = first.states;
    for fraction in &FRACTIONS[..blocks] {
        let blocked = path[((path.len() - 1) as f64 * fraction) as usize];
        lpa.edges_changed(grid.edges_through(blocked));
        grid.set_multiplier(blocked, f64::INFINITY)?;
        let clock = Instant::now();
        let repaired = lpa.search(&grid, grid.metric(), GridDistance::new(&grid, goal))?;
        let repair_ms = clock.elapsed().as_secs_f64() * 1e3;
        let (fresh, fresh_ms) = astar(&grid, start, goal)?;
        check(repaired.cost, fresh.cost)?;
        let label = format!("{:.0} % of the path", fraction * 100.0);
        row(
            terrain,
            &label,
            repaired.stats.expansions,
            fresh.stats.expansions,
            repair_ms,
            fresh_ms,
        );
        path = repaired.states;
    }
    Ok(())
}

fn astar(
    grid: &Grid<2>,
    start: covplan::lattice::Cell,
    goal: covplan::lattice::Cell,
) -> Result<(covplan::search::Path<covplan::lattice::Cell>, f64), Box<dyn std::error::Error>> {
    let clock = Instant::now();
    let path = AStar::new(grid, grid.metric(), GridDistance::new(grid, goal))
        .search(&start, GoalState(goal))?;
    Ok((path, clock.elapsed().as_secs_f64() * 1e3))
}

fn check(lpa: f64, astar: f64) -> Result<(), String> {
    if (lpa - astar).abs() <= 1e-9 * astar {
        Ok(())
    } else {
        Err(format!("LPA* found cost {lpa}, A* {astar}"))
    }
}

fn row(terrain: &str, label: &str, lpa: u64, astar: u64, lpa_ms: f64, astar_ms: f64) {
    println!(
        "| {terrain} | {label} | {lpa} | {astar} | {:.3} | {lpa_ms:.1} | {astar_ms:.1} | {:.2} |",
        lpa as f64 / astar as f64,
        lpa_ms / astar_ms
    );
}
