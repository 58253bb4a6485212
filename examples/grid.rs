//! Plans across a grid of random terrain with Dijkstra and A\* and prints what each found.
//!
//! ```text
//! cargo run --release --example grid                 # 1000 x 1000, 8-connected, seed 1
//! cargo run --release --example grid -- 300 42       # side 300, seed 42
//! ```
//!
//! The terrain multiplies each step's length by a cost in [1, 2) drawn from a fixed hash of the
//! cell and the seed; the query runs from one corner to the opposite one.

use std::process::ExitCode;

use covplan::lattice::{Grid, GridDistance, Neighbourhood};
use covplan::search::{AStar, Dijkstra, GoalState, Path};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let parse = |i: usize, default: u64, what: &str| -> Result<u64, String> {
        args.get(i).map_or(Ok(default), |s| {
            s.parse()
                .map_err(|_| format!("{what} must be a whole number, got {s:?}"))
        })
    };
    let (side, seed) = match (parse(0, 1000, "SIDE"), parse(1, 1, "SEED")) {
        (Ok(side), Ok(seed)) => (side, seed),
        (Err(e), _) | (_, Err(e)) => {
            eprintln!("error: {e}\nusage: grid [SIDE] [SEED]");
            return ExitCode::FAILURE;
        }
    };
    match run(side, seed) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(side: u64, seed: u64) -> Result<(), Box<dyn std::error::Error>> {
    let side = u32::try_from(side).map_err(|_| format!("SIDE {side} is too large"))?;
    let grid =
        Grid::new([side, side], Neighbourhood::Full)?.with_hashed_multipliers(seed, 1.0..2.0)?;
    let start = grid.cell([0, 0]).ok_or("empty grid")?;
    let goal = grid.cell([side - 1, side - 1]).ok_or("empty grid")?;
    println!(
        "grid {side} x {side}, 8-connected, step cost = length x multiplier in [1, 2) (seed {seed})"
    );
    println!("from {:?} to {:?}\n", grid.coords(start), grid.coords(goal));

    let dijkstra = Dijkstra::new(&grid, grid.metric()).search(&start, GoalState(goal))?;
    let astar = AStar::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
        .search(&start, GoalState(goal))?;
    let weighted = AStar::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
        .weight(1.5)
        .search(&start, GoalState(goal))?;

    println!(
        "{:<14} {:>6} {:>12} {:>11} {:>11} {:>11} {:>10} {:>10}",
        "algorithm", "steps", "cost", "expansions", "generated", "pushes", "stale", "ms"
    );
    for (name, path) in [
        ("Dijkstra", &dijkstra),
        ("A*", &astar),
        ("A* (eps 1.5)", &weighted),
    ] {
        print_row(name, path);
    }
    println!(
        "\nA* cost = Dijkstra cost: {}; weighted A* cost / optimum = {:.4} (bound 1.5)",
        (astar.cost - dijkstra.cost).abs() <= 1e-9 * dijkstra.cost,
        weighted.cost / dijkstra.cost
    );
    Ok(())
}

fn print_row<S>(name: &str, path: &Path<S>) {
    let s = &path.stats;
    println!(
        "{:<14} {:>6} {:>12.4} {:>11} {:>11} {:>11} {:>10} {:>10.1}",
        name,
        path.states.len() - 1,
        path.cost,
        s.expansions,
        s.generated,
        s.heap_pushes,
        s.stale_pops,
        s.elapsed.as_secs_f64() * 1e3
    );
}
