//! Property tests: every search algorithm, on every kind of lattice and with every queue, agrees
//! with an independent brute force (Floyd–Warshall) on random directed multigraphs.
//!
//! The graphs have 1 to 25 nodes and up to 4n edges, with self-loops, parallel edges and many
//! edges of weight exactly zero. Each graph is searched
//! - as a dense lattice: a `petgraph` `DiGraph` through `GraphLattice` with `EdgeWeights`;
//! - as a hashed lattice: an adjacency list through `FnLattice` with `CarriedCost`;
//!
//! each with every queue, by Dijkstra, by A\* with the zero heuristic, by A\* with a consistent
//! heuristic `λ·d*(v)` and by A\* with an admissible but inconsistent heuristic `u_v·d*(v)`
//! (independent `u_v`), where `d*` is the Floyd–Warshall distance to the goal. The closure
//! front-ends `dijkstra_fn`, `astar_fn` and `astar_fn_consistent` are checked too.

#![cfg(feature = "petgraph")]

use std::fmt::Debug;
use std::time::Duration;

use approx::relative_eq;
use covplan::lattice::{EdgeWeights, GraphLattice};
use covplan::petgraph::graph::{DiGraph, NodeIndex};
use covplan::search::{
    AStar, Admissibility, CarriedCost, Dijkstra, FnHeuristic, FnLattice, GoalState, Lattice,
    Metric, Path, QueueKind, SearchError, Stats, Zero, astar_fn, astar_fn_consistent, dijkstra_fn,
};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

/// Tolerance of cost comparisons: sums of the same edges in a different order may differ in the
/// last bits.
const TOL: f64 = 1e-9;

/// Every queue: the binary heap, the decrease-key queue and the default (a radix heap where the
/// search allows it, which is the queue most users get).
fn queues() -> [QueueKind; 3] {
    [
        QueueKind::BinaryHeap,
        QueueKind::DecreaseKey,
        QueueKind::default(),
    ]
}

/// A random search problem.
#[derive(Clone, Debug)]
struct Case {
    n: usize,
    /// `(from, to, weight)`, in insertion order.
    edges: Vec<(usize, usize, f64)>,
    start: usize,
    goal: usize,
    /// The scale of the consistent heuristic.
    lambda: f64,
    /// The per-state factors of the inconsistent heuristic.
    factors: Vec<f64>,
    /// The weight of weighted A\*.
    eps: f64,
}

/// Edge weights in [0, 10]: a good share of exact zeros, some integers (exact ties), some tenths
/// (ties in exact arithmetic that floating point breaks by an ulp: 0.1 + 0.2 > 0.3), the rest
/// uniform.
fn weight() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => Just(0.0),
        2 => (0u8..=10).prop_map(f64::from),
        2 => (0u8..=100).prop_map(|k| f64::from(k) / 10.0),
        4 => 0.0..=10.0f64,
    ]
}

/// A number in [0, 1], with the ends on their own.
fn unit() -> impl Strategy<Value = f64> {
    prop_oneof![
        1 => Just(0.0),
        1 => Just(1.0),
        4 => 0.0..=1.0f64,
    ]
}

fn case() -> impl Strategy<Value = Case> {
    (1usize..=25)
        .prop_flat_map(|n| {
            (
                Just(n),
                prop::collection::vec((0..n, 0..n, weight()), 0..=4 * n),
                0..n,
                0..n,
                unit(),
                prop::collection::vec(unit(), n),
                prop_oneof![1 => Just(1.0), 4 => 1.0..=5.0f64],
            )
        })
        .prop_map(|(n, edges, start, goal, lambda, factors, eps)| Case {
            n,
            edges,
            start,
            goal,
            lambda,
            factors,
            eps,
        })
}

/// All-pairs shortest path costs, `f64::INFINITY` where there is no path.
fn floyd_warshall(n: usize, edges: &[(usize, usize, f64)]) -> Vec<Vec<f64>> {
    let mut d = vec![vec![f64::INFINITY; n]; n];
    for (i, row) in d.iter_mut().enumerate() {
        row[i] = 0.0;
    }
    for &(u, v, w) in edges {
        if w < d[u][v] {
            d[u][v] = w;
        }
    }
    for k in 0..n {
        for i in 0..n {
            for j in 0..n {
                let via = d[i][k] + d[k][j];
                if via < d[i][j] {
                    d[i][j] = via;
                }
            }
        }
    }
    d
}

/// Everything derived from a case that the searches and the checks share.
struct Problem {
    case: Case,
    dist: Vec<Vec<f64>>,
    /// `λ·d*(v, goal)`, infinite where the goal cannot be reached.
    h_consistent: Vec<f64>,
    /// `u_v·d*(v, goal)`, infinite where the goal cannot be reached.
    h_admissible: Vec<f64>,
    graph: DiGraph<(), f64>,
    adjacency: Vec<Vec<(usize, f64)>>,
}

impl Problem {
    fn new(case: Case) -> Self {
        let dist = floyd_warshall(case.n, &case.edges);
        let scaled = |factor: f64, d: f64| {
            if d.is_finite() {
                factor * d
            } else {
                f64::INFINITY
            }
        };
        let h_consistent = (0..case.n)
            .map(|v| scaled(case.lambda, dist[v][case.goal]))
            .collect();
        let h_admissible = (0..case.n)
            .map(|v| scaled(case.factors[v], dist[v][case.goal]))
            .collect();
        let mut graph = DiGraph::new();
        for _ in 0..case.n {
            graph.add_node(());
        }
        let mut adjacency = vec![Vec::new(); case.n];
        for &(u, v, w) in &case.edges {
            graph.add_edge(NodeIndex::new(u), NodeIndex::new(v), w);
            adjacency[u].push((v, w));
        }
        Self {
            case,
            dist,
            h_consistent,
            h_admissible,
            graph,
            adjacency,
        }
    }

    fn optimum(&self) -> f64 {
        self.dist[self.case.start][self.case.goal]
    }

    /// How many states the start reaches, itself included.
    fn reachable(&self) -> u64 {
        self.dist[self.case.start]
            .iter()
            .filter(|d| d.is_finite())
            .count() as u64
    }

    /// The cheapest edge `from → to`, infinite if there is none.
    fn cheapest_edge(&self, from: usize, to: usize) -> f64 {
        self.case
            .edges
            .iter()
            .filter(|&&(u, v, _)| u == from && v == to)
            .map(|&(_, _, w)| w)
            .fold(f64::INFINITY, f64::min)
    }
}

/// What a search returned, with states as node numbers. Any other error fails the test.
#[derive(Clone, Debug, PartialEq)]
enum Outcome {
    Found {
        states: Vec<usize>,
        cost: f64,
        stats: Stats,
    },
    NoPath {
        stats: Stats,
    },
}

fn outcome<S: Debug>(
    label: &str,
    result: Result<Path<S>, SearchError<S>>,
    index: impl Fn(&S) -> usize,
) -> Result<Outcome, TestCaseError> {
    match result {
        Ok(path) => Ok(Outcome::Found {
            states: path.states.iter().map(index).collect(),
            cost: path.cost,
            stats: path.stats,
        }),
        Err(SearchError::NoPath { stats }) => Ok(Outcome::NoPath { stats }),
        Err(e) => Err(TestCaseError::fail(format!(
            "{label}: unexpected error {e:?}"
        ))),
    }
}

/// The algorithms checked on each lattice.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Algo {
    Dijkstra,
    AStarZero,
    AStarConsistent,
    AStarAdmissible,
}

const ALGOS: [Algo; 4] = [
    Algo::Dijkstra,
    Algo::AStarZero,
    Algo::AStarConsistent,
    Algo::AStarAdmissible,
];

/// How a lattice's states map to node numbers and back.
type Mapping<S> = (fn(&S) -> usize, fn(usize) -> S);

/// One search of `problem` on `lattice`, whose states map to node numbers through `index` and
/// back through `state`.
fn search<L, M>(
    problem: &Problem,
    lattice: &L,
    metric: M,
    (index, state): Mapping<L::State>,
    (algo, queue, eps): (Algo, QueueKind, f64),
    label: &str,
) -> Result<Outcome, TestCaseError>
where
    L: Lattice,
    M: Metric<L::State, L::Edge>,
{
    let start = state(problem.case.start);
    let goal = GoalState(state(problem.case.goal));
    let h_consistent = |s: &L::State| problem.h_consistent[index(s)];
    let h_admissible = |s: &L::State| problem.h_admissible[index(s)];
    let result = match algo {
        Algo::Dijkstra => Dijkstra::new(lattice, metric)
            .queue(queue)
            .search(&start, goal),
        Algo::AStarZero => AStar::new(lattice, metric, Zero)
            .queue(queue)
            .weight(eps)
            .search(&start, goal),
        Algo::AStarConsistent => AStar::new(
            lattice,
            metric,
            FnHeuristic::declared(h_consistent, Admissibility::Consistent),
        )
        .queue(queue)
        .weight(eps)
        .search(&start, goal),
        Algo::AStarAdmissible => AStar::new(
            lattice,
            metric,
            FnHeuristic::declared(h_admissible, Admissibility::Admissible),
        )
        .queue(queue)
        .weight(eps)
        .search(&start, goal),
    };
    outcome(label, result, index)
}

#[allow(
    clippy::trivially_copy_pass_by_ref,
    reason = "a state mapping takes states by reference, as the searches hand them out"
)]
fn node_index(v: &NodeIndex) -> usize {
    v.index()
}

#[allow(
    clippy::trivially_copy_pass_by_ref,
    reason = "a state mapping takes states by reference, as the searches hand them out"
)]
fn usize_index(v: &usize) -> usize {
    *v
}

/// Runs `algo` (with weight `eps`) on both lattices with each of [`queues`]: labelled outcomes,
/// dense first, each lattice's in the order of [`queues`].
fn run_everywhere(
    problem: &Problem,
    algo: Algo,
    eps: f64,
) -> Result<Vec<(String, Outcome)>, TestCaseError> {
    let dense = GraphLattice::new(&problem.graph);
    let adjacency = &problem.adjacency;
    let hashed = FnLattice::new(move |&v: &usize| adjacency[v].iter().copied());
    let mut outcomes = Vec::new();
    for queue in queues() {
        let label = format!("{algo:?} dense {queue:?} eps {eps}");
        let found = search(
            problem,
            &dense,
            EdgeWeights,
            (node_index, NodeIndex::new),
            (algo, queue, eps),
            &label,
        )?;
        outcomes.push((label, found));
    }
    for queue in queues() {
        let label = format!("{algo:?} hashed {queue:?} eps {eps}");
        let found = search(
            problem,
            &hashed,
            CarriedCost,
            (usize_index, |v| v),
            (algo, queue, eps),
            &label,
        )?;
        outcomes.push((label, found));
    }
    Ok(outcomes)
}

/// Checks that `states` is a path from start to goal along real edges whose cheapest edges add
/// up to `cost`.
fn check_path(
    problem: &Problem,
    label: &str,
    states: &[usize],
    cost: f64,
) -> Result<(), TestCaseError> {
    prop_assert_eq!(
        states.first(),
        Some(&problem.case.start),
        "{}: path does not begin at the start",
        label
    );
    prop_assert_eq!(
        states.last(),
        Some(&problem.case.goal),
        "{}: path does not end at the goal",
        label
    );
    let mut total = 0.0;
    for pair in states.windows(2) {
        let edge = problem.cheapest_edge(pair[0], pair[1]);
        prop_assert!(
            edge.is_finite(),
            "{}: no edge {} -> {} in path {:?}",
            label,
            pair[0],
            pair[1],
            states
        );
        total += edge;
    }
    prop_assert!(
        relative_eq!(total, cost, epsilon = TOL, max_relative = TOL),
        "{}: path {:?} has edges adding up to {} but reported cost {}",
        label,
        states,
        total,
        cost
    );
    Ok(())
}

/// Checks one optimal (`eps = 1`) outcome against Floyd–Warshall, and the counters that the
/// algorithm promises.
fn check_optimal(
    problem: &Problem,
    algo: Algo,
    label: &str,
    found: &Outcome,
) -> Result<(), TestCaseError> {
    let optimum = problem.optimum();
    let expands_once = matches!(
        algo,
        Algo::Dijkstra | Algo::AStarZero | Algo::AStarConsistent
    );
    match found {
        Outcome::Found {
            states,
            cost,
            stats,
        } => {
            prop_assert!(
                optimum.is_finite(),
                "{}: found {:?} but Floyd–Warshall says the goal is unreachable",
                label,
                states
            );
            prop_assert!(
                relative_eq!(*cost, optimum, epsilon = TOL, max_relative = TOL),
                "{}: cost {} but the optimum is {}",
                label,
                cost,
                optimum
            );
            check_path(problem, label, states, *cost)?;
            if expands_once {
                prop_assert_eq!(stats.reopened, 0, "{}: re-opened a state", label);
                prop_assert!(
                    stats.expansions <= problem.reachable(),
                    "{}: {} expansions of {} reachable states",
                    label,
                    stats.expansions,
                    problem.reachable()
                );
            }
            check_counters(label, stats)?;
        }
        Outcome::NoPath { stats } => {
            prop_assert!(
                optimum.is_infinite(),
                "{}: no path, but Floyd–Warshall finds one of cost {}",
                label,
                optimum
            );
            if matches!(algo, Algo::Dijkstra | Algo::AStarZero) {
                // Without pruning, "no path" means every reachable state was expanded, once.
                prop_assert_eq!(
                    stats.expansions,
                    problem.reachable(),
                    "{}: NoPath after expanding a different number of states than are reachable",
                    label
                );
            }
            check_counters(label, stats)?;
        }
    }
    Ok(())
}

/// Relations between the counters that hold for every search.
fn check_counters(label: &str, stats: &Stats) -> Result<(), TestCaseError> {
    // After re-opening, A* re-prices the path's edges to report its true cost (not counted as
    // generated successors), so this bound is for searches that did not re-open.
    prop_assert!(
        stats.reopened > 0 || stats.edge_evaluations <= stats.generated,
        "{}: more edge evaluations than generated successors: {:?}",
        label,
        stats
    );
    prop_assert!(
        stats.stale_pops < stats.heap_pushes.max(1),
        "{}: more stale pops than pushes: {:?}",
        label,
        stats
    );
    Ok(())
}

/// `stats` without the fields allowed to differ between the two queues.
fn comparable(found: &Outcome) -> Outcome {
    let mut found = found.clone();
    let (Outcome::Found { stats, .. } | Outcome::NoPath { stats }) = &mut found;
    stats.elapsed = Duration::ZERO;
    stats.stale_pops = 0;
    found
}

fn stats_of(found: &Outcome) -> &Stats {
    let (Outcome::Found { stats, .. } | Outcome::NoPath { stats }) = found;
    stats
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Dijkstra, A* with the zero, a consistent and an inconsistent admissible heuristic, on the
    /// dense and the hashed lattice with both queues, all find the Floyd–Warshall optimum (or
    /// all report NoPath), along a real path whose edges add up to the reported cost.
    #[test]
    fn all_algorithms_find_the_optimum(case in case()) {
        let problem = Problem::new(case);
        for algo in ALGOS {
            let outcomes = run_everywhere(&problem, algo, 1.0)?;
            for (label, found) in &outcomes {
                check_optimal(&problem, algo, label, found)?;
            }
            // The queues are documented to pop in the same order: identical paths, costs and
            // counters (except stale pops, which the decrease-key queue never has).
            for group in outcomes.chunks(queues().len()) {
                let (heap_label, heap) = &group[0];
                for (label, other) in &group[1..] {
                    prop_assert_eq!(
                        comparable(heap),
                        comparable(other),
                        "{} and {} differ",
                        heap_label,
                        label
                    );
                }
                let (dk_label, dk) = &group[1];
                prop_assert_eq!(stats_of(dk).stale_pops, 0, "{}: stale pops", dk_label);
            }
        }
    }

    /// The closure front-ends agree with Floyd–Warshall too (`astar_fn` with the inconsistent
    /// heuristic: it re-opens states because the admissibility is unknown).
    #[test]
    fn closure_searches_find_the_optimum(case in case()) {
        let problem = Problem::new(case);
        let (start, goal) = (problem.case.start, problem.case.goal);
        let adjacency = &problem.adjacency;
        let successors = |&v: &usize| adjacency[v].clone();
        let found = outcome(
            "dijkstra_fn",
            dijkstra_fn(&start, successors, |&v| v == goal),
            usize_index,
        )?;
        check_optimal(&problem, Algo::Dijkstra, "dijkstra_fn", &found)?;
        let found = outcome(
            "astar_fn",
            astar_fn(&start, successors, |&v| problem.h_admissible[v], |&v| v == goal),
            usize_index,
        )?;
        check_optimal(&problem, Algo::AStarAdmissible, "astar_fn", &found)?;
        let found = outcome(
            "astar_fn_consistent",
            astar_fn_consistent(&start, successors, |&v| problem.h_consistent[v], |&v| v == goal),
            usize_index,
        )?;
        check_optimal(&problem, Algo::AStarConsistent, "astar_fn_consistent", &found)?;
    }

    /// Weighted A* with weight ε returns a valid path costing at most ε times the optimum, with
    /// either heuristic, on either lattice, with either queue.
    #[test]
    fn weighted_astar_is_within_its_bound(case in case()) {
        let problem = Problem::new(case);
        let optimum = problem.optimum();
        let eps = problem.case.eps;
        for algo in [Algo::AStarConsistent, Algo::AStarAdmissible] {
            for (label, found) in run_everywhere(&problem, algo, eps)? {
                match found {
                    Outcome::Found { states, cost, .. } => {
                        prop_assert!(optimum.is_finite(), "{}: found an unreachable goal", label);
                        prop_assert!(
                            cost <= eps * optimum + TOL,
                            "{}: cost {} exceeds {} x optimum {}",
                            label,
                            cost,
                            eps,
                            optimum
                        );
                        prop_assert!(
                            cost >= optimum - TOL * optimum.max(1.0),
                            "{}: cost {} is below the optimum {}",
                            label,
                            cost,
                            optimum
                        );
                        check_path(&problem, &label, &states, cost)?;
                    }
                    Outcome::NoPath { .. } => prop_assert!(
                        optimum.is_infinite(),
                        "{}: no path, but the optimum is {}",
                        label,
                        optimum
                    ),
                }
            }
        }
    }

    /// Start == goal: a path of the start alone, cost 0, nothing expanded, for every algorithm
    /// on every lattice and queue, whatever the graph around it.
    #[test]
    fn start_equal_to_goal_is_a_one_state_path(mut case in case()) {
        case.goal = case.start;
        let problem = Problem::new(case);
        let start = problem.case.start;
        for algo in ALGOS {
            for (label, found) in run_everywhere(&problem, algo, problem.case.eps)? {
                let Outcome::Found { states, cost, stats } = found else {
                    return Err(TestCaseError::fail(format!("{label}: no path to the start")));
                };
                prop_assert_eq!(states, vec![start], "{}", label);
                prop_assert_eq!(cost.to_bits(), 0.0f64.to_bits(), "{}: cost {}", label, cost);
                prop_assert_eq!(stats.expansions, 0, "{}", label);
            }
        }
    }

    /// Dijkstra with a goal predicate reaches the nearest of several goals.
    #[test]
    fn dijkstra_reaches_the_nearest_of_several_goals(
        case in case(),
        goals in prop::collection::vec(any::<bool>(), 25),
    ) {
        let problem = Problem::new(case);
        let start = problem.case.start;
        let is_goal = |v: usize| goals[v];
        let nearest = (0..problem.case.n)
            .filter(|&v| is_goal(v))
            .map(|v| problem.dist[start][v])
            .fold(f64::INFINITY, f64::min);
        let adjacency = &problem.adjacency;
        let hashed = FnLattice::new(move |&v: &usize| adjacency[v].iter().copied());
        let dense = GraphLattice::new(&problem.graph);
        let results = [
            outcome(
                "dense",
                Dijkstra::new(&dense, EdgeWeights).search(&NodeIndex::new(start), |v: &NodeIndex| {
                    is_goal(v.index())
                }),
                node_index,
            )?,
            outcome(
                "hashed",
                Dijkstra::new(&hashed, CarriedCost).search(&start, |&v: &usize| is_goal(v)),
                usize_index,
            )?,
        ];
        for found in results {
            match found {
                Outcome::Found { states, cost, .. } => {
                    let last = *states.last().expect("a path has a state");
                    prop_assert!(is_goal(last), "path ends at {} which is no goal", last);
                    prop_assert!(
                        relative_eq!(cost, nearest, epsilon = TOL, max_relative = TOL),
                        "cost {} but the nearest goal costs {}",
                        cost,
                        nearest
                    );
                    prop_assert!(
                        relative_eq!(
                            cost,
                            problem.dist[start][last],
                            epsilon = TOL,
                            max_relative = TOL
                        ),
                        "cost {} but the goal reached costs {}",
                        cost,
                        problem.dist[start][last]
                    );
                }
                Outcome::NoPath { .. } => {
                    prop_assert!(nearest.is_infinite(), "no path, but a goal at {}", nearest);
                }
            }
        }
    }
}
