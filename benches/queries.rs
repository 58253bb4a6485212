//! Many short queries on one map: covplan's A* with a [`SearchSpace`] kept between queries,
//! covplan's A* allocating per query, `pathfinding`'s `astar`, and (on the arena map)
//! `petgraph`'s `astar` on an explicit graph of the map.
//!
//! ```text
//! cargo bench --bench queries            # COVPLAN_PAIRED_ROUNDS rounds (default 7)
//! ```
//!
//! Two sets of queries:
//! - `open1024`: 200 queries of about ten steps on an open 1024 × 1024 8-connected grid;
//! - `arena`: the 160 scenarios of the MovingAI arena map (`data/movingai`), octile
//!   with no corner cutting, each length checked against the `.scen` file before timing.
//!
//! Every contender runs the whole set once per round, in an order that rotates each round; the
//! table gives the median time per query and the median of the per-round ratios to covplan with
//! a space.

use std::hint::black_box;
use std::time::Instant;

use covplan::lattice::{Cell, Grid, GridDistance, Neighbourhood, movingai};
use covplan::petgraph::graph::{DiGraph, NodeIndex};
use covplan::search::{AStar, GoalState, Heuristic, SearchSpace};
use ordered_float::OrderedFloat;

/// A set of queries on one grid.
struct Queries {
    name: &'static str,
    grid: Grid<2>,
    pairs: Vec<(Cell, Cell)>,
    graph: DiGraph<(), f64, u32>,
}

impl Queries {
    fn new(name: &'static str, grid: Grid<2>, pairs: Vec<(Cell, Cell)>) -> Self {
        let mut graph = DiGraph::with_capacity(grid.len(), grid.len() * 8);
        for _ in 0..grid.len() {
            graph.add_node(());
        }
        for i in 0..grid.len() as u32 {
            for (to, step) in grid.neighbours(Cell(i)) {
                if let Some(cost) = grid.move_cost(Cell(i), step as usize, to) {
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
            pairs,
            graph,
        }
    }

    fn covplan(&self, space: Option<&mut SearchSpace>) -> f64 {
        let mut total = 0.0;
        let mut space = space;
        for &(start, goal) in &self.pairs {
            let mut search = AStar::new(
                &self.grid,
                self.grid.metric(),
                GridDistance::new(&self.grid, goal),
            );
            let found = match space.as_deref_mut() {
                Some(space) => search.search_in(space, &start, GoalState(goal)),
                None => search.search(&start, GoalState(goal)),
            };
            total += found.expect("covplan finds a path").cost;
        }
        total
    }

    fn pathfinding(&self) -> f64 {
        let grid = &self.grid;
        let mut total = 0.0;
        for &(start, goal) in &self.pairs {
            let mut h = GridDistance::new(grid, goal);
            let (_, cost) = pathfinding::directed::astar::astar(
                &start.0,
                |&n| {
                    grid.neighbours(Cell(n)).filter_map(move |(to, step)| {
                        grid.move_cost(Cell(n), step as usize, to)
                            .map(|c| (to.0, OrderedFloat(c)))
                    })
                },
                |&n| OrderedFloat(h.estimate(&Cell(n))),
                |&n| n == goal.0,
            )
            .expect("pathfinding finds a path");
            total += cost.0;
        }
        total
    }

    fn petgraph(&self) -> f64 {
        let mut total = 0.0;
        for &(start, goal) in &self.pairs {
            let mut h = GridDistance::new(&self.grid, goal);
            let (cost, _) = covplan::petgraph::algo::astar(
                &self.graph,
                NodeIndex::new(start.0 as usize),
                |n| n.index() == goal.0 as usize,
                |e| *e.weight(),
                |n| h.estimate(&Cell(n.index() as u32)),
            )
            .expect("petgraph finds a path");
            total += cost;
        }
        total
    }
}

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
    let open = Grid::new([1024, 1024], Neighbourhood::Full).expect("open grid");
    let mut state = 0x5EED_u64;
    let mut next = |n: u32| {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((state >> 33) % u64::from(n)) as u32
    };
    let open_pairs = (0..200)
        .map(|_| {
            let (x, y) = (next(1000) + 12, next(1000) + 12);
            let (dx, dy) = (next(21), next(21));
            (
                open.cell([x, y]).unwrap(),
                open.cell([x + dx - 10, y + dy - 10]).unwrap(),
            )
        })
        .collect();
    let arena = movingai::load_map("data/movingai/arena.map").expect("arena map");
    let scenarios =
        movingai::load_scenarios("data/movingai/arena.map.scen").expect("arena scenarios");
    let arena_pairs = scenarios
        .iter()
        .map(|s| (s.start_cell(&arena).unwrap(), s.goal_cell(&arena).unwrap()))
        .collect();
    let sets = [
        Queries::new("open1024", open, open_pairs),
        Queries::new("arena", arena, arena_pairs),
    ];
    // The arena lengths against the file, by every contender.
    let expected: f64 = scenarios.iter().map(|s| s.optimal).sum();
    let tolerance: f64 = scenarios.iter().map(|s| s.tolerance).sum();
    let arena_set = &sets[1];
    for (name, total) in [
        ("covplan", arena_set.covplan(None)),
        ("pathfinding", arena_set.pathfinding()),
        ("petgraph", arena_set.petgraph()),
    ] {
        assert!(
            (total - expected).abs() <= tolerance,
            "{name}: {total} against {expected}"
        );
    }

    println!(
        "\nPaired measurement, {rounds} rounds: median µs per query (median ratio to covplan with a space)\n"
    );
    println!("| queries | covplan, space | covplan, fresh | pathfinding | petgraph |");
    println!("|---|---:|---:|---:|---:|");
    for set in &sets {
        let mut space = SearchSpace::new();
        let names = ["space", "fresh", "pathfinding", "petgraph"];
        let mut times = vec![Vec::new(); names.len()];
        for round in 0..rounds {
            for k in 0..names.len() {
                let i = (round + k) % names.len();
                let run = |space: &mut SearchSpace| match i {
                    0 => set.covplan(Some(space)),
                    1 => set.covplan(None),
                    2 => set.pathfinding(),
                    _ => set.petgraph(),
                };
                black_box(run(&mut space));
                let started = Instant::now();
                black_box(run(&mut space));
                times[i].push(started.elapsed().as_secs_f64() * 1e6 / set.pairs.len() as f64);
            }
            eprint!("\r{}: round {}/{rounds}", set.name, round + 1);
        }
        eprintln!();
        let cells: Vec<String> = (0..names.len())
            .map(|i| {
                let ratio = median((0..rounds).map(|r| times[i][r] / times[0][r]).collect());
                format!("{:.2} ({ratio:.2}×)", median(times[i].clone()))
            })
            .collect();
        println!("| {} | {} |", set.name, cells.join(" | "));
    }
}
