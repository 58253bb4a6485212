//! The bucket queue (`QueueKind::Buckets`) against the exact queues, and the checks on a
//! metric's declared `min_cost`.

#![cfg(feature = "petgraph")]
#![allow(
    clippy::float_cmp,
    reason = "costs compared exactly are sums of exactly representable values, derived by hand"
)]

use std::fmt::Debug;

use covplan::lattice::{EdgeWeights, GraphLattice, Grid, GridDistance, Neighbourhood};
use covplan::petgraph::graph::{DiGraph, NodeIndex};
use covplan::search::{
    AStar, CarriedCost, Dijkstra, FnLattice, GoalState, LraStar, Metric, Path, QueueKind,
    SearchError, Zero,
};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

/// `inner` declaring `min_cost`.
#[derive(Clone, Copy, Debug)]
struct Floored<M> {
    inner: M,
    min_cost: f64,
}

impl<S, E, M: Metric<S, E>> Metric<S, E> for Floored<M> {
    fn cost(&mut self, from: &S, to: &S, edge: E) -> Option<f64> {
        self.inner.cost(from, to, edge)
    }
    fn estimate(&self, from: &S, to: &S, edge: E) -> f64 {
        self.inner.estimate(from, to, edge)
    }
    fn min_cost(&self) -> f64 {
        self.min_cost
    }
}

/// A random graph whose edges cost at least `min_cost`, many exactly that (ties) or that plus an
/// integer (more ties), the rest anything above it.
#[derive(Clone, Debug)]
struct Case {
    n: usize,
    edges: Vec<(usize, usize, f64)>,
    start: usize,
    goal: usize,
    goals: Vec<bool>,
    min_cost: f64,
}

fn case() -> impl Strategy<Value = Case> {
    // 1e-12: costs past 2^40 bands, where each cost is a band of its own.
    let min_cost = prop_oneof![
        Just(1e-12),
        Just(1e-3),
        Just(0.5),
        Just(1.0),
        Just(7.0),
        0.01..5.0f64
    ];
    (1usize..=30, min_cost)
        .prop_flat_map(|(n, min_cost)| {
            let above = prop_oneof![
                3 => Just(0.0),
                3 => (0u8..=4).prop_map(f64::from),
                4 => 0.0..=10.0f64,
            ];
            (
                Just(n),
                prop::collection::vec((0..n, 0..n, above), 0..=4 * n),
                0..n,
                0..n,
                prop::collection::vec(prop::bool::weighted(0.2), n),
                Just(min_cost),
            )
        })
        .prop_map(|(n, edges, start, goal, goals, min_cost)| Case {
            n,
            edges: edges
                .into_iter()
                .map(|(u, v, above)| (u, v, min_cost + above))
                .collect(),
            start,
            goal,
            goals,
            min_cost,
        })
}

/// A path as node numbers with its cost, or `None` for no path; any other error fails.
fn found<S: Debug>(
    label: &str,
    result: Result<Path<S>, SearchError<S>>,
    index: impl Fn(&S) -> usize,
) -> Result<Option<(Vec<usize>, f64)>, TestCaseError> {
    match result {
        Ok(path) => Ok(Some((path.states.iter().map(index).collect(), path.cost))),
        Err(SearchError::NoPath { .. }) => Ok(None),
        Err(e) => Err(TestCaseError::fail(format!("{label}: {e:?}"))),
    }
}

/// The cheapest edge `from → to` of `edges`.
fn cheapest(edges: &[(usize, usize, f64)], from: usize, to: usize) -> Option<f64> {
    edges
        .iter()
        .filter(|&&(u, v, _)| (u, v) == (from, to))
        .map(|&(_, _, w)| w)
        .reduce(f64::min)
}

/// Checks that `states` runs from `start` along real edges whose costs add up to `cost`, in the
/// order the search adds them (so bit for bit).
fn check_chain(
    edges: &[(usize, usize, f64)],
    start: usize,
    (states, cost): &(Vec<usize>, f64),
) -> Result<(), TestCaseError> {
    prop_assert_eq!(states.first(), Some(&start));
    let mut total = 0.0;
    for pair in states.windows(2) {
        let edge = cheapest(edges, pair[0], pair[1]);
        prop_assert!(edge.is_some(), "no edge {} -> {}", pair[0], pair[1]);
        total += edge.unwrap_or_default();
    }
    prop_assert_eq!(total.to_bits(), cost.to_bits(), "chain {:?}", states);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(384))]

    /// On graphs whose edges all cost at least the declared minimum, Dijkstra on the bucket queue
    /// finds the costs of the exact radix queue bit for bit, to one goal and to the nearest of
    /// several, on a dense and a hashed lattice; of several equally near goals it returns the
    /// same one (lowest slot).
    #[test]
    fn bucket_queue_finds_the_exact_costs(case in case()) {
        let mut graph = DiGraph::<(), f64>::new();
        let nodes: Vec<_> = (0..case.n).map(|_| graph.add_node(())).collect();
        let mut adjacency = vec![Vec::new(); case.n];
        for &(u, v, w) in &case.edges {
            graph.add_edge(nodes[u], nodes[v], w);
            adjacency[u].push((v, w));
        }
        let dense = GraphLattice::new(&graph);
        let hashed = FnLattice::new(|&v: &usize| adjacency[v].clone());
        let min_cost = case.min_cost;
        let goals = &case.goals;
        for (label, goal) in [("one goal", None), ("goals", Some(goals))] {
            let is_goal = |v: usize| goal.map_or(v == case.goal, |goals| goals[v]);
            let on_dense = |queue| {
                let result = Dijkstra::new(&dense, Floored { inner: EdgeWeights, min_cost })
                    .queue(queue)
                    .search(&nodes[case.start], |v: &NodeIndex| is_goal(v.index()));
                found(label, result, |v: &NodeIndex| v.index())
            };
            let on_hashed = |queue| {
                let result = Dijkstra::new(&hashed, Floored { inner: CarriedCost, min_cost })
                    .queue(queue)
                    .search(&case.start, |&v: &usize| is_goal(v));
                found(label, result, |&v| v)
            };
            let exact = on_dense(QueueKind::Radix)?;
            let buckets = on_dense(QueueKind::Buckets)?;
            prop_assert_eq!(on_dense(QueueKind::Auto)?, buckets.clone(), "{}", label);
            let hashed_exact = on_hashed(QueueKind::Radix)?;
            let hashed_buckets = on_hashed(QueueKind::Buckets)?;
            match (&exact, &buckets, &hashed_exact, &hashed_buckets) {
                (Some(e), Some(b), Some(he), Some(hb)) => {
                    prop_assert_eq!(e.1.to_bits(), b.1.to_bits(), "{}: {:?} {:?}", label, e, b);
                    prop_assert_eq!(he.1.to_bits(), e.1.to_bits(), "{}", label);
                    prop_assert_eq!(hb.1.to_bits(), e.1.to_bits(), "{}", label);
                    // The dense slots are the node numbers: the same goal.
                    prop_assert_eq!(e.0.last(), b.0.last(), "{}", label);
                    for path in [e, b, he, hb] {
                        check_chain(&case.edges, case.start, path)?;
                        prop_assert!(is_goal(*path.0.last().unwrap_or(&usize::MAX)));
                    }
                }
                (None, None, None, None) => {}
                _ => prop_assert!(false, "{}: the queues disagree on reachability", label),
            }
        }
    }
}

/// Two paths of exactly equal cost, `0 → 1 → 3` and `0 → 2 → 3`: the exact order expands 1
/// first (lower slot) and keeps its path; the bucket queue expands the band {1, 2} newest first,
/// so 2 first, and keeps that path. `Auto` picks the bucket queue on a metric with a minimum.
#[test]
fn auto_picks_the_bucket_queue_and_ties_may_differ() {
    let mut graph = DiGraph::<(), f64>::new();
    let n: Vec<_> = (0..4).map(|_| graph.add_node(())).collect();
    // petgraph lists a node's edges newest first: 1, then 2.
    for (u, v) in [(0, 2), (0, 1), (1, 3), (2, 3)] {
        graph.add_edge(n[u], n[v], 1.0);
    }
    let lattice = GraphLattice::new(&graph);
    let metric = Floored {
        inner: EdgeWeights,
        min_cost: 1.0,
    };
    let run = |queue| {
        let path = Dijkstra::new(&lattice, metric)
            .queue(queue)
            .search(&n[0], GoalState(n[3]))
            .unwrap();
        assert_eq!(path.cost, 2.0);
        path.states.iter().map(|v| v.index()).collect::<Vec<_>>()
    };
    assert_eq!(run(QueueKind::Radix), [0, 1, 3]);
    assert_eq!(run(QueueKind::Buckets), [0, 2, 3]);
    assert_eq!(run(QueueKind::Auto), [0, 2, 3]);
    // Without a declared minimum, `Auto` is the exact radix heap.
    let exact = Dijkstra::new(&lattice, EdgeWeights)
        .search(&n[0], GoalState(n[3]))
        .unwrap();
    assert_eq!(exact.states, [n[0], n[1], n[3]]);
}

/// A subnormal minimum is too small for bands: the search falls back to the exact queue (and
/// finds the right cost), and the bucket queue is refused.
#[test]
fn a_subnormal_minimum_falls_back_to_the_exact_queue() {
    let tiny = 1e-309;
    // 0 → 1 → 2 costs 2·tiny, the direct 0 → 2 costs 3·tiny.
    let lattice = FnLattice::new(move |&v: &usize| match v {
        0 => vec![(1, tiny), (2, 3.0 * tiny)],
        1 => vec![(2, tiny)],
        _ => vec![],
    });
    let metric = Floored {
        inner: CarriedCost,
        min_cost: tiny,
    };
    let path = Dijkstra::new(&lattice, metric)
        .search(&0, GoalState(2))
        .unwrap();
    assert_eq!((path.states, path.cost), (vec![0, 1, 2], 2.0 * tiny));
    let refused = Dijkstra::new(&lattice, metric)
        .queue(QueueKind::Buckets)
        .search(&0, GoalState(2));
    assert!(
        matches!(refused, Err(SearchError::QueueNeedsMinimumCost)),
        "{refused:?}"
    );
}

/// On terrain with continuous multipliers there are no ties, so the bucket queue returns the
/// exact queue's path itself, on 2-D and 3-D grids.
#[test]
fn bucket_queue_returns_the_exact_path_on_grids() {
    fn check<const D: usize>(dims: [u32; D], pairs: &[([u32; D], [u32; D])]) {
        for neighbourhood in [Neighbourhood::Orthogonal, Neighbourhood::Full] {
            let grid = Grid::new(dims, neighbourhood)
                .unwrap()
                .with_hashed_multipliers(11, 1.0..4.0)
                .unwrap();
            assert!(grid.metric().min_cost() >= 1.0);
            for &(from, to) in pairs {
                let (start, goal) = (grid.cell(from).unwrap(), grid.cell(to).unwrap());
                let run = |queue| {
                    Dijkstra::new(&grid, grid.metric())
                        .queue(queue)
                        .search(&start, GoalState(goal))
                        .unwrap()
                };
                let (exact, buckets) = (run(QueueKind::Radix), run(QueueKind::Buckets));
                assert_eq!(exact.states, buckets.states, "{from:?} -> {to:?}");
                assert_eq!(exact.cost.to_bits(), buckets.cost.to_bits());
                let astar = AStar::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
                    .search(&start, GoalState(goal))
                    .unwrap();
                assert_eq!(astar.cost.to_bits(), buckets.cost.to_bits());
            }
        }
    }
    check(
        [40, 30],
        &[([0, 0], [39, 29]), ([20, 3], [1, 28]), ([5, 5], [5, 5])],
    );
    check(
        [12, 9, 10],
        &[([0, 0, 0], [11, 8, 9]), ([6, 0, 9], [0, 8, 2])],
    );
}

#[test]
fn grid_min_cost_is_the_cheapest_step() {
    let grid = Grid::new([3, 3], Neighbourhood::Full)
        .unwrap()
        .with_multipliers(vec![
            2.0,
            1.5,
            f64::INFINITY,
            3.0,
            1.25,
            2.0,
            9.0,
            4.0,
            1.75,
        ])
        .unwrap();
    assert_eq!(grid.metric().min_cost(), 1.25);
    let walls = Grid::new([2, 1], Neighbourhood::Orthogonal)
        .unwrap()
        .with_multipliers(vec![f64::INFINITY; 2])
        .unwrap();
    assert_eq!(walls.metric().min_cost(), 0.0);
}

/// The chain `0 → 1 → 2 → 3`, whose middle edge costs `middle`.
fn chain(middle: f64) -> FnLattice<usize, impl FnMut(&usize) -> Vec<(usize, f64)>> {
    FnLattice::new(move |&v: &usize| match v {
        0 => vec![(1, 1.0)],
        1 => vec![(2, middle)],
        2 => vec![(3, 1.0)],
        _ => vec![],
    })
}

/// Every search refuses a cost below the declared minimum, naming the edge, and keeps its
/// statistics.
#[test]
fn a_cost_below_the_declared_minimum_is_an_error() {
    let lattice = chain(0.5);
    let metric = Floored {
        inner: CarriedCost,
        min_cost: 0.75,
    };
    let mut results = Vec::new();
    for queue in [
        QueueKind::Auto,
        QueueKind::Buckets,
        QueueKind::Radix,
        QueueKind::BinaryHeap,
        QueueKind::DecreaseKey,
    ] {
        results.push(
            Dijkstra::new(&lattice, metric)
                .queue(queue)
                .search(&0, GoalState(3)),
        );
        if queue != QueueKind::Buckets {
            results.push(
                AStar::new(&lattice, metric, Zero)
                    .queue(queue)
                    .search(&0, GoalState(3)),
            );
        }
    }
    results.push(LraStar::new(&lattice, metric, Zero).search(&0, GoalState(3)));
    for result in results {
        let Err(SearchError::CostBelowMinimum {
            from,
            to,
            cost,
            min_cost,
            stats,
        }) = result
        else {
            panic!("expected CostBelowMinimum, got {result:?}");
        };
        assert_eq!((from, to, cost, min_cost), (1, 2, 0.5, 0.75));
        assert_eq!(stats.edge_evaluations, 2);
    }
    let message = Dijkstra::new(&lattice, metric)
        .search(&0, GoalState(3))
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("0.5") && message.contains("0.75") && message.contains("1 -> 2"),
        "{message}"
    );
    // With a minimum declared, the other bad values are told apart as without one.
    for (middle, expected) in [
        (f64::NAN, "InvalidCost"),
        (-1.0, "InvalidCost"),
        (-0.0, "CostBelowMinimum"),
    ] {
        let result = Dijkstra::new(&chain(middle), metric).search(&0, GoalState(3));
        let name = match result {
            Err(SearchError::InvalidCost { .. }) => "InvalidCost",
            Err(SearchError::CostBelowMinimum { .. }) => "CostBelowMinimum",
            _ => "something else",
        };
        assert_eq!(name, expected, "{middle}: {result:?}");
    }
    let blocked = Dijkstra::new(&chain(f64::INFINITY), metric).search(&0, GoalState(3));
    assert!(
        matches!(blocked, Err(SearchError::NoPath { .. })),
        "{blocked:?}"
    );
    // A cost of exactly the minimum is fine.
    let path = Dijkstra::new(&chain(0.75), metric)
        .search(&0, GoalState(3))
        .unwrap();
    assert_eq!(path.cost, 2.75);
}

#[test]
fn an_invalid_declared_minimum_is_an_error() {
    for bad in [f64::NAN, -1.0, f64::INFINITY] {
        let metric = Floored {
            inner: CarriedCost,
            min_cost: bad,
        };
        let lattice = chain(1.0);
        for result in [
            Dijkstra::new(&lattice, metric).search(&0, GoalState(3)),
            Dijkstra::new(&lattice, metric)
                .queue(QueueKind::Buckets)
                .search(&0, GoalState(3)),
            AStar::new(&lattice, metric, Zero).search(&0, GoalState(3)),
            LraStar::new(&lattice, metric, Zero).search(&0, GoalState(3)),
        ] {
            let Err(SearchError::InvalidMinimumCost { min_cost }) = result else {
                panic!("expected InvalidMinimumCost for {bad}, got {result:?}");
            };
            assert_eq!(min_cost.to_bits(), bad.to_bits());
        }
    }
    let message = SearchError::<u32>::InvalidMinimumCost { min_cost: -1.0 }.to_string();
    assert!(
        message.contains("-1") && message.contains("non-negative"),
        "{message}"
    );
}

/// A metric whose costs depend on the route, as seeded inverse kinematics' do.
#[derive(Clone, Copy, Debug)]
struct RouteDependent;

impl Metric<usize, f64> for RouteDependent {
    fn cost(&mut self, _: &usize, _: &usize, edge: f64) -> Option<f64> {
        Some(edge)
    }
    fn min_cost(&self) -> f64 {
        1.0
    }
    fn route_dependent(&self) -> bool {
        true
    }
}

/// The bucket queue is refused where its pops would not be final: A*, a metric without a
/// positive minimum, route-dependent costs. `Auto` falls back to the exact queues there.
#[test]
fn the_bucket_queue_is_refused_where_it_would_be_wrong() {
    let lattice = chain(1.0);
    let floored = Floored {
        inner: CarriedCost,
        min_cost: 1.0,
    };
    let refused = [
        AStar::new(&lattice, floored, Zero)
            .queue(QueueKind::Buckets)
            .search(&0, GoalState(3)),
        Dijkstra::new(&lattice, CarriedCost)
            .queue(QueueKind::Buckets)
            .search(&0, GoalState(3)),
        Dijkstra::new(&lattice, RouteDependent)
            .queue(QueueKind::Buckets)
            .search(&0, GoalState(3)),
    ];
    for result in refused {
        assert!(
            matches!(result, Err(SearchError::QueueNeedsMinimumCost)),
            "{result:?}"
        );
    }
    let message = SearchError::<u32>::QueueNeedsMinimumCost.to_string();
    assert!(
        message.contains("min_cost") && message.contains("QueueKind::Auto"),
        "{message}"
    );
    for path in [
        AStar::new(&lattice, floored, Zero).search(&0, GoalState(3)),
        Dijkstra::new(&lattice, RouteDependent).search(&0, GoalState(3)),
    ] {
        assert_eq!(path.unwrap().cost, 3.0);
    }
}

/// A metric with no declared minimum may return −0, which costs nothing, on every queue.
#[test]
fn negative_zero_costs_nothing() {
    let lattice = chain(-0.0);
    for queue in [QueueKind::Auto, QueueKind::Radix, QueueKind::BinaryHeap] {
        let path = Dijkstra::new(&lattice, CarriedCost)
            .queue(queue)
            .search(&0, GoalState(3))
            .unwrap();
        assert_eq!((path.cost, path.states.len()), (2.0, 4));
    }
}
