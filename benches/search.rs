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
//! After the criterion run, the bench prints a table of median times and ratios read from
//! `target/criterion`.

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

use covplan::lattice::{Cell, EdgeWeights, GraphLattice, Grid, GridDistance, Neighbourhood};
use covplan::petgraph::graph::{DiGraph, NodeIndex};
use covplan::search::{AStar, Dijkstra, GoalState, Heuristic, Lattice, QueueKind};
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
        let mut graph = DiGraph::with_capacity(grid.len(), grid.len() * grid.steps().len());
        for _ in 0..grid.len() {
            graph.add_node(());
        }
        for i in 0..grid.len() as u32 {
            for (to, step) in grid.neighbours(Cell(i)) {
                if let Some(cost) = grid.step_cost(step as usize, to) {
                    graph.add_edge(
                        NodeIndex::new(i as usize),
                        NodeIndex::new(to.0 as usize),
                        cost,
                    );
                }
            }
        }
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
/// `covplan` runs with its default queue ([`QueueKind::Auto`]: a radix heap here), the next two
/// with the other queues.
const CONTENDERS: [&str; 6] = [
    "covplan",
    "covplan-binary-heap",
    "covplan-decrease-key",
    "covplan-petgraph",
    "pathfinding",
    "petgraph",
];
const GRIDS: [&str; 2] = ["3d26", "2d8"];

fn main() {
    let mut criterion = Criterion::default().configure_from_args();
    Case::new(GRIDS[0], [100, 100, 100]).bench(&mut criterion);
    Case::new(GRIDS[1], [1000, 1000]).bench(&mut criterion);
    criterion.final_summary();
    print_table();
}

/// Prints the median times of the last run and each one's ratio to covplan's, as Markdown.
fn print_table() {
    let root = std::env::var_os("CARGO_TARGET_DIR")
        .map_or_else(
            || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target"),
            PathBuf::from,
        )
        .join("criterion");
    let median_ms = |group: &str, name: &str| -> Option<f64> {
        let text =
            std::fs::read_to_string(root.join(group).join(name).join("new/estimates.json")).ok()?;
        let json: serde_json::Value = serde_json::from_str(&text).ok()?;
        Some(json["median"]["point_estimate"].as_f64()? / 1e6)
    };
    let names = CONTENDERS;
    println!("\n| grid | algorithm | {} |", names.join(" | "));
    println!("|---|---|{}", "---:|".repeat(names.len()));
    for grid in GRIDS {
        for algorithm in ALGORITHMS {
            let group = format!("{algorithm}_{grid}");
            let Some(base) = median_ms(&group, "covplan") else {
                continue;
            };
            let cells: Vec<String> = names
                .iter()
                .map(|name| {
                    median_ms(&group, name).map_or_else(
                        || "–".to_owned(),
                        |ms| format!("{ms:.0} ms ({:.2}×)", ms / base),
                    )
                })
                .collect();
            println!("| {grid} | {algorithm} | {} |", cells.join(" | "));
        }
    }
    println!(
        "\nratios are to covplan with its default queue: covplan takes 1/ratio of the time of the others"
    );
}
