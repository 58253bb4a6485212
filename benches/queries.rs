//! Many short queries on one map: covplan's A* with a [`SearchSpace`] kept between queries and
//! allocating per query, covplan's `astar_fn_consistent` on the closures `pathfinding` is given,
//! a bare A\* (stamped arrays and a binary heap, no tie rule, statistics or checks) as a floor,
//! `pathfinding`'s `astar`, and `petgraph`'s `astar` on an explicit graph of the map.
//!
//! ```text
//! cargo bench --bench queries            # COVPLAN_PAIRED_ROUNDS rounds (default 7)
//! ```
//!
//! Two sets of queries:
//! - `open1024`: 200 queries of about ten steps on an open 1024 × 1024 8-connected grid;
//! - `arena`: the 160 scenarios of the embedded MovingAI arena map (`data/movingai`), octile
//!   with no corner cutting, each contender's lengths checked against the `.scen` file before
//!   timing.
//!
//! Every contender runs the whole set once per round, in an order that rotates each round; the
//! table gives the median time per query and the median of the per-round ratios to covplan with
//! a space. The criterion group `queries_arena` of the `search` bench times the same runs.

#[path = "common/queries.rs"]
mod queries;

use std::hint::black_box;
use std::time::Instant;

use covplan::search::SearchSpace;
use queries::{CONTENDERS, Queries};

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

fn main() {
    let rounds: usize = std::env::var("COVPLAN_PAIRED_ROUNDS")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(7);
    if std::env::args().any(|a| a == "--test") || rounds == 0 {
        return;
    }
    let (arena, expected, tolerance) = Queries::arena();
    arena.check(expected, tolerance);
    let sets = [Queries::open1024(), arena];

    println!(
        "\nPaired measurement, {rounds} rounds: median µs per query (median ratio to covplan with a space)\n"
    );
    println!(
        "| queries | covplan, space | covplan, fresh | covplan, closures | bare A* | pathfinding | petgraph |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|");
    for set in &sets {
        let mut space = SearchSpace::new();
        let n = CONTENDERS.len();
        let mut times = vec![Vec::new(); n];
        for round in 0..rounds {
            for k in 0..n {
                let i = (round + k) % n;
                black_box(set.run(i, &mut space));
                let started = Instant::now();
                black_box(set.run(i, &mut space));
                times[i].push(started.elapsed().as_secs_f64() * 1e6 / set.pairs.len() as f64);
            }
            eprint!("\r{}: round {}/{rounds}", set.name, round + 1);
        }
        eprintln!();
        let cells: Vec<String> = (0..n)
            .map(|i| {
                let ratio = median((0..rounds).map(|r| times[i][r] / times[0][r]).collect());
                format!("{:.2} ({ratio:.2}×)", median(times[i].clone()))
            })
            .collect();
        println!("| {} | {} |", set.name, cells.join(" | "));
    }
}
