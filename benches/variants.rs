//! The A\* variants on one long query: A\*, weighted A\* and ARA\*.
//!
//! ```text
//! cargo bench --bench variants
//! ```
//!
//! The 1000 × 1000 8-connected grid of the `search` bench (entering a cell costs the step's
//! length times a multiplier in [1, 2) from a fixed hash of the cell), searched from one corner
//! to the opposite one with the grid's consistent lattice distance:
//! - `variants/astar`: A\*, the optimum;
//! - `variants/astar-w3`: weighted A\* at ε = 3, which is ARA\*'s first iteration;
//! - `variants/ara`: ARA\* from ε = 3 down to 1 in steps of 0.5, to its proof of optimality.
//!
//! Before timing, the bench asserts that ARA\* ends at A\*'s cost and that every solution keeps
//! its bound. The comparison across problems, with ARA\*'s first-solution times, is in
//! `docs/results/variants.md`.

use std::hint::black_box;
use std::time::Duration;

use covplan::lattice::{Grid, GridDistance, Neighbourhood};
use covplan::search::{AStar, Ara, GoalState};
use criterion::{Criterion, criterion_group, criterion_main};

fn benches(c: &mut Criterion) {
    let grid = Grid::new([1000, 1000], Neighbourhood::Full)
        .and_then(|grid| grid.with_hashed_multipliers(7, 1.0..2.0))
        .expect("grid");
    let (start, goal) = (
        grid.cell([0, 0]).expect("corner"),
        grid.cell([999, 999]).expect("corner"),
    );
    let astar = || {
        AStar::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
            .search(&start, GoalState(goal))
            .expect("a path")
    };
    let ara = || {
        Ara::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
            .search(&start, GoalState(goal))
            .expect("a path")
    };
    let optimum = astar().cost;
    let found = ara();
    assert!(found.complete && (found.path.cost - optimum).abs() < 1e-9 * optimum);
    assert!(
        found
            .solutions
            .iter()
            .all(|s| s.cost <= s.bound * optimum * (1.0 + 1e-12))
    );

    let mut group = c.benchmark_group("variants");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(8));
    group.bench_function("astar", |b| b.iter(|| black_box(astar().cost)));
    group.bench_function("astar-w3", |b| {
        b.iter(|| {
            let path = AStar::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
                .weight(3.0)
                .search(&start, GoalState(goal))
                .expect("a path");
            black_box(path.cost)
        });
    });
    group.bench_function("ara", |b| b.iter(|| black_box(ara().path.cost)));
    group.finish();
}

criterion_group!(variants, benches);
criterion_main!(variants);
