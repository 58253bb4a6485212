//! covplan's Dijkstra and A* against `pathfinding` and `petgraph` on large grids.
//!
//! ```text
//! cargo bench --bench search
//! ```
//!
//! Two grids, each searched from one corner to the opposite one:
//! - `3d26`: 100 × 100 × 100, 26-connected (1e6 cells, 2.6e7 edges);
//! - `2d8`: 1000 × 1000, 8-connected (1e6 cells, 8e6 edges).
//!
//! Entering a cell costs the step's length times a multiplier in [1, 2) from a fixed hash of the
//! cell. Every contender searches the same grid with the same heuristic (the grid's consistent
//! lattice distance); before timing, the bench asserts that all of them return the same cost.
//! covplan and `pathfinding` search the implicit grid, `petgraph` an explicit `DiGraph` of it
//! (built once, outside the timing); `covplan-petgraph` is covplan on that same `DiGraph`.
//!
//! The groups `queries_open1024` and `queries_arena` time many short queries on one map (see the
//! `queries` bench): 200 ten-step queries on an open 1024 × 1024 grid, and the 160 scenarios of
//! the MovingAI arena map, each iteration the whole set, for covplan with a kept `SearchSpace`,
//! without one, through `astar_fn_consistent`, `pathfinding` and `petgraph`.
//!
//! After the criterion groups (reports in `target/criterion`), the bench times every contender
//! again in interleaved rounds and prints median times and paired ratios to covplan as Markdown
//! (`COVPLAN_PAIRED_ROUNDS`, default 7; 0 skips it).

#[path = "common/queries.rs"]
mod queries;

use std::hint::black_box;
use std::time::{Duration, Instant};

use covplan::lattice::{Cell, EdgeWeights, GraphLattice, Grid, GridDistance, Neighbourhood};
use covplan::petgraph::graph::{DiGraph, NodeIndex};
use covplan::search::{AStar, Dijkstra, GoalState, Heuristic, Lattice, QueueKind, SearchSpace};
use criterion::{BenchmarkId, Criterion, SamplingMode};
use ordered_float::OrderedFloat;

/// A contender: its name and a run that returns the cost it found.
type Contender<'a> = (&'static str, Box<dyn Fn() -> f64 + 'a>);

/// The seed of the terrain hash.
const SEED: u64 = 0x00C0_FFEE;

/// One benchmark grid and everything built from it.
struct Case<const D: usize> {
    name: &'static str,
    grid: Grid<D>,
    start: Cell,
    goal: Cell,
    graph: DiGraph<(), f64, u32>,
}

impl<const D: usize> Case<D> {
    fn new(name: &'static str, dims: [u32; D]) -> Self {
        let grid = Grid::new(dims, Neighbourhood::Full)
            .and_then(|g| g.with_hashed_multipliers(SEED, 1.0..2.0))
            .expect("benchmark grid");
        let start = grid.cell([0; D]).expect("start");
        let goal = grid.cell(dims.map(|n| n - 1)).expect("goal");
        let graph = queries::explicit_graph(&grid);
        Self {
            name,
            grid,
            start,
            goal,
            graph,
        }
    }

    fn h(&self, cell: u32) -> f64 {
        GridDistance::new(&self.grid, self.goal).estimate(&Cell(cell))
    }

    fn pathfinding_successors(&self, cell: u32) -> impl Iterator<Item = (u32, OrderedFloat<f64>)> {
        self.grid.neighbours(Cell(cell)).filter_map(|(to, step)| {
            self.grid
                .step_cost(step as usize, to)
                .map(|cost| (to.0, OrderedFloat(cost)))
        })
    }

    fn covplan_dijkstra(&self, queue: QueueKind) -> f64 {
        Dijkstra::new(&self.grid, self.grid.metric())
            .queue(queue)
            .search(&self.start, GoalState(self.goal))
            .expect("covplan dijkstra")
            .cost
    }

    fn covplan_astar(&self, queue: QueueKind) -> f64 {
        AStar::new(
            &self.grid,
            self.grid.metric(),
            GridDistance::new(&self.grid, self.goal),
        )
        .queue(queue)
        .search(&self.start, GoalState(self.goal))
        .expect("covplan astar")
        .cost
    }

    fn covplan_graph_dijkstra(&self) -> f64 {
        let lattice = GraphLattice::new(&self.graph);
        Dijkstra::new(&lattice, EdgeWeights)
            .search(&self.node(self.start), GoalState(self.node(self.goal)))
            .expect("covplan dijkstra on petgraph")
            .cost
    }

    fn covplan_graph_astar(&self) -> f64 {
        let lattice = GraphLattice::new(&self.graph);
        let h = covplan::search::FnHeuristic::declared(
            |n: &NodeIndex| self.h(n.index() as u32),
            covplan::search::Admissibility::Consistent,
        );
        AStar::new(&lattice, EdgeWeights, h)
            .search(&self.node(self.start), GoalState(self.node(self.goal)))
            .expect("covplan astar on petgraph")
            .cost
    }

    fn pathfinding_dijkstra(&self) -> f64 {
        let goal = self.goal.0;
        pathfinding::directed::dijkstra::dijkstra(
            &self.start.0,
            |&n| self.pathfinding_successors(n),
            |&n| n == goal,
        )
        .expect("pathfinding dijkstra")
        .1
        .0
    }

    fn pathfinding_astar(&self) -> f64 {
        let goal = self.goal.0;
        pathfinding::directed::astar::astar(
            &self.start.0,
            |&n| self.pathfinding_successors(n),
            |&n| OrderedFloat(self.h(n)),
            |&n| n == goal,
        )
        .expect("pathfinding astar")
        .1
        .0
    }

    fn petgraph_dijkstra(&self) -> f64 {
        let goal = self.node(self.goal);
        let costs = covplan::petgraph::algo::dijkstra(
            &self.graph,
            self.node(self.start),
            Some(goal),
            |e| *e.weight(),
        );
        costs[&goal]
    }

    fn petgraph_astar(&self) -> f64 {
        let goal = self.node(self.goal);
        covplan::petgraph::algo::astar(
            &self.graph,
            self.node(self.start),
            |n| n == goal,
            |e| *e.weight(),
            |n| self.h(n.index() as u32),
        )
        .expect("petgraph astar")
        .0
    }

    fn node(&self, cell: Cell) -> NodeIndex {
        NodeIndex::new(self.grid.index_of(&cell).expect("cell in grid"))
    }

    /// The contenders of one algorithm, by name: [`CONTENDERS`].
    fn contenders(&self, algorithm: &str) -> Vec<Contender<'_>> {
        let dijkstra = algorithm == "dijkstra";
        let covplan = move |queue| -> Box<dyn Fn() -> f64 + '_> {
            if dijkstra {
                Box::new(move || self.covplan_dijkstra(queue))
            } else {
                Box::new(move || self.covplan_astar(queue))
            }
        };
        let pick = |d: fn(&Self) -> f64, a: fn(&Self) -> f64| -> Box<dyn Fn() -> f64 + '_> {
            let run = if dijkstra { d } else { a };
            Box::new(move || run(self))
        };
        let runs = [
            covplan(QueueKind::Auto),
            covplan(QueueKind::Radix),
            covplan(QueueKind::BinaryHeap),
            covplan(QueueKind::DecreaseKey),
            pick(Self::covplan_graph_dijkstra, Self::covplan_graph_astar),
            pick(Self::pathfinding_dijkstra, Self::pathfinding_astar),
            pick(Self::petgraph_dijkstra, Self::petgraph_astar),
        ];
        CONTENDERS.into_iter().zip(runs).collect()
    }

    fn bench(&self, c: &mut Criterion) {
        for algorithm in ALGORITHMS {
            let contenders = self.contenders(algorithm);
            let reference = contenders[0].1();
            for (name, run) in &contenders {
                let cost = run();
                assert!(
                    (cost - reference).abs() <= 1e-9 * reference,
                    "{} {algorithm}: {name} returned cost {cost}, covplan {reference}",
                    self.name
                );
            }
            let mut group = c.benchmark_group(format!("{algorithm}_{}", self.name));
            group
                .sample_size(10)
                .sampling_mode(SamplingMode::Flat)
                .warm_up_time(Duration::from_millis(500))
                .measurement_time(Duration::from_secs(3));
            for (name, run) in &contenders {
                group.bench_function(BenchmarkId::from_parameter(name), |b| {
                    b.iter(|| black_box(run()));
                });
            }
            group.finish();
        }
    }
}

const ALGORITHMS: [&str; 2] = ["dijkstra", "astar"];
/// `covplan` runs with its default queue ([`QueueKind::Auto`]: the bucket queue for Dijkstra, the
/// radix heap for A\*), the next three with the other queues. For A\*, `covplan-radix` is the
/// default again, so its ratio to `covplan` shows the noise of the run.
const CONTENDERS: [&str; 7] = [
    "covplan",
    "covplan-radix",
    "covplan-binary-heap",
    "covplan-decrease-key",
    "covplan-petgraph",
    "pathfinding",
    "petgraph",
];
const GRIDS: [&str; 2] = ["3d26", "2d8"];

fn main() {
    let rounds = std::env::var("COVPLAN_PAIRED_ROUNDS")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(7);
    let mut criterion = Criterion::default().configure_from_args();
    let grid3 = Case::new(GRIDS[0], [100, 100, 100]);
    let grid2 = Case::new(GRIDS[1], [1000, 1000]);
    grid3.bench(&mut criterion);
    grid2.bench(&mut criterion);
    let (arena, expected, tolerance) = queries::Queries::arena();
    arena.check(expected, tolerance);
    for set in [queries::Queries::open1024(), arena] {
        bench_queries(&mut criterion, &set);
    }
    criterion.final_summary();
    if rounds > 0 {
        let mut rows = grid3.paired(rounds);
        rows.extend(grid2.paired(rounds));
        print_table(&rows, rounds);
    }
}

/// The criterion group of a many-query set: each contender runs the whole set per iteration.
fn bench_queries(c: &mut Criterion, set: &queries::Queries) {
    let mut group = c.benchmark_group(format!("queries_{}", set.name));
    group
        .sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    let mut space = SearchSpace::new();
    for (i, name) in queries::CONTENDERS.iter().enumerate() {
        group.bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter(|| black_box(set.run(i, &mut space)));
        });
    }
    group.finish();
}

/// One grid and algorithm of the paired measurement: per contender, the median time and the
/// median of its per-round ratios to covplan's time.
struct Row {
    grid: &'static str,
    algorithm: &'static str,
    medians_ms: Vec<f64>,
    ratios: Vec<f64>,
}

impl<const D: usize> Case<D> {
    /// Times every contender once per round (after an untimed warm-up run), in an order that
    /// rotates each round, so that all of them meet the same drift in machine speed (on a shared
    /// VM it reached 1.7× within minutes, which distorts ratios between criterion groups measured
    /// minutes apart).
    fn paired(&self, rounds: usize) -> Vec<Row> {
        ALGORITHMS
            .into_iter()
            .map(|algorithm| {
                let contenders = self.contenders(algorithm);
                let n = contenders.len();
                let mut times = vec![Vec::new(); n];
                for round in 0..rounds {
                    for k in 0..n {
                        let i = (round + k) % n;
                        // A first run warms caches and the allocator after the previous
                        // contender, as criterion's warm-up does; the second is timed.
                        black_box(contenders[i].1());
                        let started = Instant::now();
                        black_box(contenders[i].1());
                        times[i].push(started.elapsed().as_secs_f64() * 1e3);
                    }
                    eprint!(
                        "\rpaired {} {algorithm}: round {}/{rounds}",
                        self.name,
                        round + 1
                    );
                }
                eprintln!();
                let ratios = (0..n)
                    .map(|i| median((0..rounds).map(|r| times[i][r] / times[0][r]).collect()))
                    .collect();
                Row {
                    grid: self.name,
                    algorithm,
                    medians_ms: times.into_iter().map(median).collect(),
                    ratios,
                }
            })
            .collect()
    }
}

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

/// Prints the paired measurement as Markdown, then covplan's time over each library's against
/// the targets (0.5 of pathfinding's, 0.3 of petgraph's).
fn print_table(rows: &[Row], rounds: usize) {
    println!("\nPaired measurement, {rounds} rounds: median time (median ratio to covplan)\n");
    println!("| grid | algorithm | {} |", CONTENDERS.join(" | "));
    println!("|---|---|{}", "---:|".repeat(CONTENDERS.len()));
    for row in rows {
        let cells: Vec<String> = row
            .medians_ms
            .iter()
            .zip(&row.ratios)
            .map(|(ms, ratio)| format!("{ms:.0} ms ({ratio:.2}×)"))
            .collect();
        println!(
            "| {} | {} | {} |",
            row.grid,
            row.algorithm,
            cells.join(" | ")
        );
    }
    println!(
        "\n| grid | algorithm | covplan ÷ pathfinding (target ≤ 0.5) | covplan ÷ petgraph (target ≤ 0.3) |"
    );
    println!("|---|---|---:|---:|");
    let index = |name: &str| CONTENDERS.iter().position(|&c| c == name).unwrap_or(0);
    for row in rows {
        let [pathfinding, petgraph] =
            [index("pathfinding"), index("petgraph")].map(|i| 1.0 / row.ratios[i]);
        let mark = |value: f64, target: f64| if value <= target { "met" } else { "missed" };
        println!(
            "| {} | {} | {pathfinding:.2} ({}) | {petgraph:.2} ({}) |",
            row.grid,
            row.algorithm,
            mark(pathfinding, 0.5),
            mark(petgraph, 0.3)
        );
    }
}
