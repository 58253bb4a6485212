//! The A\* variants on one long query each: Dijkstra, A\*, weighted A\*, ARA\*, focal search,
//! bidirectional Dijkstra, NBA\* and an LPA\* repair.
//!
//! ```text
//! cargo bench --bench variants
//! ```
//!
//! Two grids, searched from one corner to the opposite one with the grid's consistent lattice
//! distance (and, backward, the distance to the start): the 1000 × 1000 8-connected grid and the
//! 100 × 100 × 100 26-connected grid of the `search` bench, where entering a cell costs the step's
//! length times a multiplier in [1, 2) from a fixed hash of the cell.
//! - `variants-GRID/dijkstra`, `/astar`: the optima;
//! - `/astar-w3`: weighted A\* at ε = 3, which is ARA\*'s first iteration;
//! - `/ara`: ARA\* from ε = 3 down to 1 in steps of 0.5, to its proof of optimality;
//! - `/focal-2`: focal search at w = 2, choosing by `h`;
//! - `/focal-2-steps`: the same, choosing by the number of steps to the goal (the Chebyshev
//!   distance in cells), the secondary estimate Pearl and Kim propose;
//! - `/bidirectional-dijkstra`, `/nba-star`: the two bidirectional searches;
//! - `/lpa-repair` (2-D): LPA\* repairing its path after the cell at 90 % of it is blocked (the
//!   search before the block is set-up, not timed).
//!
//! Before timing, the bench checks every cost against the optimum (equal for the optimal
//! searches, within the bound for the bounded ones) and prints each variant's expansions, which
//! `docs/results/variants.md` tabulates beside these times.

use std::hint::black_box;
use std::time::Duration;

use covplan::lattice::{Cell, Grid, GridDistance, Neighbourhood};
use covplan::search::{
    AStar, Ara, Bidirectional, Dijkstra, FnHeuristic, Focal, GoalState, Lpa, Path,
};
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};

/// A variant: its bench name, its bound on the cost (1 for the optimal ones), and a run.
type Variant<'a> = (&'static str, f64, Box<dyn Fn() -> Path<Cell> + 'a>);

fn contenders<const D: usize>(grid: &Grid<D>, start: Cell, goal: Cell) -> Vec<Variant<'_>> {
    let to_goal = move || GridDistance::new(grid, goal);
    let to_start = move || GridDistance::new(grid, start);
    let goal_coords = grid.coords(goal);
    let steps_to_goal = move || {
        FnHeuristic::new(move |cell: &Cell| {
            let coords = grid.coords(*cell);
            (0..D)
                .map(|axis| coords[axis].abs_diff(goal_coords[axis]))
                .max()
                .map_or(0.0, f64::from)
        })
    };
    vec![
        (
            "dijkstra",
            1.0,
            Box::new(move || {
                Dijkstra::new(grid, grid.metric())
                    .search(&start, GoalState(goal))
                    .expect("a path")
            }),
        ),
        (
            "astar",
            1.0,
            Box::new(move || {
                AStar::new(grid, grid.metric(), to_goal())
                    .search(&start, GoalState(goal))
                    .expect("a path")
            }),
        ),
        (
            "astar-w3",
            3.0,
            Box::new(move || {
                AStar::new(grid, grid.metric(), to_goal())
                    .weight(3.0)
                    .search(&start, GoalState(goal))
                    .expect("a path")
            }),
        ),
        (
            "ara",
            1.0,
            Box::new(move || {
                Ara::new(grid, grid.metric(), to_goal())
                    .search(&start, GoalState(goal))
                    .expect("a path")
                    .path
            }),
        ),
        (
            "focal-2",
            2.0,
            Box::new(move || {
                Focal::new(grid, grid.metric(), to_goal())
                    .weight(2.0)
                    .search(&start, GoalState(goal))
                    .expect("a path")
            }),
        ),
        (
            "focal-2-steps",
            2.0,
            Box::new(move || {
                Focal::new(grid, grid.metric(), to_goal())
                    .weight(2.0)
                    .secondary(steps_to_goal())
                    .search(&start, GoalState(goal))
                    .expect("a path")
            }),
        ),
        (
            "bidirectional-dijkstra",
            1.0,
            Box::new(move || {
                Bidirectional::dijkstra(grid, grid.metric())
                    .search(&start, &goal)
                    .expect("a path")
            }),
        ),
        (
            "nba-star",
            1.0,
            Box::new(move || {
                Bidirectional::new(grid, grid.metric(), to_goal(), to_start())
                    .search(&start, &goal)
                    .expect("a path")
            }),
        ),
    ]
}

fn bench_grid<const D: usize>(c: &mut Criterion, name: &str, grid: &Grid<D>) {
    let start = grid.cell([0; D]).expect("corner");
    let goal = grid.cell(grid.dims().map(|n| n - 1)).expect("corner");
    let variants = contenders(grid, start, goal);
    let optimum = (variants[0].2)().cost;
    for (variant, bound, run) in &variants {
        let path = run();
        assert!(
            path.cost <= bound * optimum * (1.0 + 1e-12) && path.cost >= optimum * (1.0 - 1e-12),
            "{name}/{variant}: cost {} against optimum {optimum}",
            path.cost
        );
        eprintln!(
            "{name}/{variant}: {} expansions, cost {:.6} × optimum",
            path.stats.expansions,
            path.cost / optimum
        );
    }
    let mut group = c.benchmark_group(format!("variants-{name}"));
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(8));
    for (variant, _, run) in &variants {
        group.bench_function(*variant, |b| b.iter(|| black_box(run().cost)));
    }
    group.finish();
}

/// LPA\* on the 2-D grid: the search before the block is set-up; the repair is timed.
fn bench_repair(c: &mut Criterion, grid: &Grid<2>) {
    let start = grid.cell([0, 0]).expect("corner");
    let goal = grid.cell([999, 999]).expect("corner");
    let blocked_before = || {
        let mut grid = grid.clone();
        let mut lpa = Lpa::new(&grid, start, goal).expect("ends in the grid");
        let first = lpa
            .search(&grid, grid.metric(), GridDistance::new(&grid, goal))
            .expect("a path");
        let blocked = first.states[(first.states.len() - 1) * 9 / 10];
        lpa.edges_changed(grid.edges_through(blocked));
        grid.set_multiplier(blocked, f64::INFINITY)
            .expect("a cell of the grid");
        (grid, lpa)
    };
    let (grid_after, mut lpa) = blocked_before();
    let repaired = lpa
        .search(
            &grid_after,
            grid_after.metric(),
            GridDistance::new(&grid_after, goal),
        )
        .expect("a path");
    let fresh = AStar::new(
        &grid_after,
        grid_after.metric(),
        GridDistance::new(&grid_after, goal),
    )
    .search(&start, GoalState(goal))
    .expect("a path");
    assert!((repaired.cost - fresh.cost).abs() <= 1e-9 * fresh.cost);
    eprintln!(
        "2d-1000/lpa-repair: {} expansions, fresh A* {}",
        repaired.stats.expansions, fresh.stats.expansions
    );
    let mut group = c.benchmark_group("variants-2d-1000");
    group.sample_size(10);
    group.bench_function("lpa-repair", |b| {
        b.iter_batched(
            blocked_before,
            |(grid, mut lpa)| {
                let path = lpa
                    .search(&grid, grid.metric(), GridDistance::new(&grid, goal))
                    .expect("a path");
                black_box(path.cost)
            },
            BatchSize::PerIteration,
        );
    });
    group.finish();
}

fn benches(c: &mut Criterion) {
    let plane = Grid::new([1000, 1000], Neighbourhood::Full)
        .and_then(|grid| grid.with_hashed_multipliers(7, 1.0..2.0))
        .expect("grid");
    bench_grid(c, "2d-1000", &plane);
    bench_repair(c, &plane);
    let cube = Grid::new([100, 100, 100], Neighbourhood::Full)
        .and_then(|grid| grid.with_hashed_multipliers(0x00C0_FFEE, 1.0..2.0))
        .expect("grid");
    bench_grid(c, "3d-100", &cube);
}

criterion_group!(variants, benches);
criterion_main!(variants);
