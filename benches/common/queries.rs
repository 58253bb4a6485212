//! The many-query sets of the `queries` and `search` benches: short queries on one map, and a
//! run of the whole set by each contender (covplan with a kept [`SearchSpace`] and without,
//! covplan's closure front-end as code ported from `pathfinding` would call it, a bare A\* as a
//! floor, `pathfinding`'s `astar`, and `petgraph`'s `astar` on an explicit graph of the map). Each run returns the sum
//! of the lengths found, which the benches check.

use std::cell::RefCell;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

use covplan::lattice::{Cell, Grid, GridDistance, Neighbourhood, movingai};
use covplan::petgraph::graph::{DiGraph, NodeIndex};
use covplan::search::{
    AStar, GoalState, Heuristic, Lattice, Metric, SearchSpace, astar_fn_consistent,
};
use ordered_float::OrderedFloat;

/// `grid` as an explicit `petgraph` graph: an edge per move its corner rule allows, costing what
/// the grid's metric charges.
pub(crate) fn explicit_graph<const D: usize>(grid: &Grid<D>) -> DiGraph<(), f64, u32> {
    let mut graph = DiGraph::with_capacity(grid.len(), grid.len() * grid.steps().len());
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
    graph
}

/// A set of queries on one grid.
pub(crate) struct Queries {
    pub(crate) name: &'static str,
    pub(crate) grid: Grid<2>,
    pub(crate) pairs: Vec<(Cell, Cell)>,
    graph: DiGraph<(), f64, u32>,
    minimal: RefCell<Minimal>,
}

/// A bare A\*'s per-cell arrays, kept between queries and stamped with the query that wrote
/// them: what a short query costs with no tie rule, no statistics and no checks of user values.
struct Minimal {
    g: Vec<f64>,
    closed: Vec<bool>,
    stamp: Vec<u32>,
    query: u32,
    heap: BinaryHeap<Reverse<(u64, u32)>>,
    successors: Vec<(Cell, u32)>,
}

impl Queries {
    pub(crate) fn new(name: &'static str, grid: Grid<2>, pairs: Vec<(Cell, Cell)>) -> Self {
        let graph = explicit_graph(&grid);
        let minimal = RefCell::new(Minimal {
            g: vec![f64::INFINITY; grid.len()],
            closed: vec![false; grid.len()],
            stamp: vec![0; grid.len()],
            query: 0,
            heap: BinaryHeap::new(),
            successors: Vec::new(),
        });
        Self {
            name,
            grid,
            pairs,
            graph,
            minimal,
        }
    }

    pub(crate) fn covplan(&self, space: Option<&mut SearchSpace>) -> f64 {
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

    /// [`astar_fn_consistent`] with the successor and heuristic closures of [`Self::pathfinding`].
    pub(crate) fn closures(&self) -> f64 {
        let grid = &self.grid;
        let mut total = 0.0;
        for &(start, goal) in &self.pairs {
            let mut h = GridDistance::new(grid, goal);
            let path = astar_fn_consistent(
                &start.0,
                |&n| {
                    grid.neighbours(Cell(n)).filter_map(move |(to, step)| {
                        grid.move_cost(Cell(n), step as usize, to)
                            .map(|c| (to.0, c))
                    })
                },
                |&n| h.estimate(&Cell(n)),
                |&n| n == goal.0,
            )
            .expect("astar_fn_consistent finds a path");
            total += path.cost;
        }
        total
    }

    /// The bare A\* of [`Minimal`] on the grid's successors and metric: a floor for the loop.
    pub(crate) fn minimal(&self) -> f64 {
        let grid = &self.grid;
        let mut metric = grid.metric();
        let minimal = &mut *self.minimal.borrow_mut();
        let mut total = 0.0;
        for &(start, goal) in &self.pairs {
            minimal.query += 1;
            let query = minimal.query;
            minimal.heap.clear();
            let mut h = GridDistance::new(grid, goal);
            let s = start.0 as usize;
            (minimal.stamp[s], minimal.g[s], minimal.closed[s]) = (query, 0.0, false);
            minimal
                .heap
                .push(Reverse((h.estimate(&start).to_bits(), start.0)));
            while let Some(Reverse((_, u))) = minimal.heap.pop() {
                let ui = u as usize;
                if minimal.closed[ui] {
                    continue;
                }
                if u == goal.0 {
                    total += minimal.g[ui];
                    break;
                }
                minimal.closed[ui] = true;
                minimal.successors.clear();
                grid.successors(&Cell(u), &mut minimal.successors);
                for &(v, step) in &minimal.successors {
                    let vi = v.0 as usize;
                    if minimal.stamp[vi] != query {
                        (minimal.stamp[vi], minimal.g[vi], minimal.closed[vi]) =
                            (query, f64::INFINITY, false);
                    }
                    if minimal.closed[vi] {
                        continue;
                    }
                    let Some(cost) = metric.cost(&Cell(u), &v, step) else {
                        continue;
                    };
                    let g = minimal.g[ui] + cost;
                    if g < minimal.g[vi] {
                        minimal.g[vi] = g;
                        minimal
                            .heap
                            .push(Reverse(((g + h.estimate(&v)).to_bits(), v.0)));
                    }
                }
            }
        }
        total
    }

    pub(crate) fn pathfinding(&self) -> f64 {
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

    pub(crate) fn petgraph(&self) -> f64 {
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

/// The contenders' names, in the order of [`Queries::run`].
pub(crate) const CONTENDERS: [&str; 6] = [
    "space",
    "fresh",
    "closures",
    "minimal",
    "pathfinding",
    "petgraph",
];

impl Queries {
    /// Runs the whole set with contender `i` of [`CONTENDERS`] (`space` is the covplan one's).
    pub(crate) fn run(&self, i: usize, space: &mut SearchSpace) -> f64 {
        match i {
            0 => self.covplan(Some(space)),
            1 => self.covplan(None),
            2 => self.closures(),
            3 => self.minimal(),
            4 => self.pathfinding(),
            _ => self.petgraph(),
        }
    }

    /// 200 queries of about ten steps (each coordinate 0 to 20 cells away) on an open
    /// 1024 × 1024 8-connected grid, from a fixed seed.
    pub(crate) fn open1024() -> Self {
        let open = Grid::new([1024, 1024], Neighbourhood::Full).expect("open grid");
        let mut state = 0x5EED_u64;
        let mut next = |n: u32| {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            ((state >> 33) % u64::from(n)) as u32
        };
        let pairs = (0..200)
            .map(|_| {
                let (x, y) = (next(1000) + 12, next(1000) + 12);
                let (dx, dy) = (next(21), next(21));
                (
                    open.cell([x, y]).unwrap(),
                    open.cell([x + dx - 10, y + dy - 10]).unwrap(),
                )
            })
            .collect();
        Self::new("open1024", open, pairs)
    }

    /// The 160 scenarios of the embedded MovingAI arena map (octile, no corner cutting), and the
    /// sum of their lengths and of their tolerances by the `.scen` file.
    pub(crate) fn arena() -> (Self, f64, f64) {
        let (grid, scenarios) = movingai::arena().expect("the embedded arena map");
        let pairs = scenarios
            .iter()
            .map(|s| (s.start_cell(&grid).unwrap(), s.goal_cell(&grid).unwrap()))
            .collect();
        let expected = scenarios.iter().map(|s| s.optimal).sum();
        let tolerance = scenarios.iter().map(|s| s.tolerance).sum();
        (Self::new("arena", grid, pairs), expected, tolerance)
    }

    /// Checks that every contender's lengths add up to `expected` within `tolerance`.
    pub(crate) fn check(&self, expected: f64, tolerance: f64) {
        let mut space = SearchSpace::new();
        for (i, name) in CONTENDERS.iter().enumerate() {
            let total = self.run(i, &mut space);
            assert!(
                (total - expected).abs() <= tolerance,
                "{}: {name} found {total} against {expected}",
                self.name
            );
        }
    }
}
