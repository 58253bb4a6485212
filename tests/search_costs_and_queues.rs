//! Edge costs (zero, NaN and negative, impassable), the work counters against the calls made,
//! and the queues: stale pops of the lazy heap against none with decrease-key, and deterministic
//! searches, on hashed lattices and petgraph graphs.
//!
//! Every expected value here is either derived by hand (the comment next to it says how) or
//! computed by an independent route.

#![cfg(feature = "petgraph")]
#![allow(
    clippy::float_cmp,
    reason = "costs compared exactly are sums of exactly representable values, derived by hand"
)]

mod common;

use std::time::Duration;

use approx::assert_relative_eq;
use covplan::lattice::{Cell, EdgeWeights, GraphLattice, Grid, GridDistance, Neighbourhood};
use covplan::petgraph::graph::DiGraph;
use covplan::search::{
    AStar, Admissibility, CarriedCost, Dijkstra, FnHeuristic, FnLattice, GoalState, Lattice,
    Metric, Path, QueueKind, SearchError, Stats, Zero, dijkstra_fn,
};

use common::search::{QUEUES, edge_list};

fn without_elapsed(mut stats: Stats) -> Stats {
    stats.elapsed = Duration::ZERO;
    stats
}

// ---------------------------------------------------------------------------------------------
// Edge costs

#[test]
fn zero_cost_edges_cost_nothing() {
    // A chain 0 → 1 → ... → 9 of zero-cost edges, with zero-cost back edges and self-loops.
    let mut edges = Vec::new();
    for v in 0..9 {
        edges.push((v, v + 1, 0.0));
        edges.push((v + 1, v, 0.0));
        edges.push((v, v, 0.0));
    }
    let lattice = edge_list(&edges);
    let mut graph = DiGraph::<(), f64>::new();
    let nodes: Vec<_> = (0..10).map(|_| graph.add_node(())).collect();
    for &(u, v, w) in &edges {
        graph.add_edge(nodes[u], nodes[v], w);
    }
    let dense = GraphLattice::new(&graph);
    for queue in QUEUES {
        let path = Dijkstra::new(&lattice, CarriedCost)
            .queue(queue)
            .search(&0, GoalState(9))
            .unwrap();
        assert_eq!(path.cost, 0.0);
        assert_eq!(path.states, (0..10).collect::<Vec<_>>());
        let path = AStar::new(&lattice, CarriedCost, FnHeuristic::new(|_: &usize| 0.0))
            .queue(queue)
            .search(&0, GoalState(9))
            .unwrap();
        assert_eq!(path.cost, 0.0);
        assert_eq!(path.states, (0..10).collect::<Vec<_>>());
        let path = Dijkstra::new(&dense, EdgeWeights)
            .queue(queue)
            .search(&nodes[0], GoalState(nodes[9]))
            .unwrap();
        assert_eq!(path.cost, 0.0);
        assert_eq!(path.states, nodes);
    }
    // Negative zero is zero: accepted, and the cost stays +0.
    let path = dijkstra_fn(&0u32, |&n| [(n + 1, -0.0)], |&n| n == 3).unwrap();
    assert_eq!(path.cost.to_bits(), 0.0f64.to_bits());
    assert_eq!(path.states, [0, 1, 2, 3]);
}

#[test]
fn nan_and_negative_edge_costs_are_invalid() {
    for bad in [f64::NAN, -1.0, -1e-300, f64::NEG_INFINITY] {
        // 0 → 1 costs 1, 1 → 2 is bad, 2 → 3 costs 1. The search expands 0 and 1, and fails
        // on the second edge it evaluates.
        let lattice = edge_list(&[(0, 1, 1.0), (1, 2, bad), (2, 3, 1.0)]);
        for queue in QUEUES {
            let dijkstra = Dijkstra::new(&lattice, CarriedCost)
                .queue(queue)
                .search(&0, GoalState(3));
            let astar = AStar::new(&lattice, CarriedCost, Zero)
                .queue(queue)
                .search(&0, GoalState(3));
            for result in [dijkstra, astar] {
                let Err(SearchError::InvalidCost {
                    from,
                    to,
                    cost,
                    stats,
                }) = result
                else {
                    panic!("expected InvalidCost for {bad}, got {result:?}");
                };
                assert_eq!((from, to), (1, 2));
                assert_eq!(cost.to_bits(), bad.to_bits());
                assert_eq!(stats.expansions, 2);
                assert_eq!(stats.edge_evaluations, 2);
            }
        }
    }
    // On a petgraph graph the error names the nodes.
    let mut graph = DiGraph::<(), f64>::new();
    let [a, b, c] = [(); 3].map(|()| graph.add_node(()));
    graph.add_edge(a, b, 1.0);
    graph.add_edge(b, c, -2.0);
    let lattice = GraphLattice::new(&graph);
    let result = Dijkstra::new(&lattice, EdgeWeights).search(&a, GoalState(c));
    let Err(SearchError::InvalidCost {
        from,
        to,
        cost,
        stats,
    }) = result
    else {
        panic!("expected InvalidCost, got {result:?}");
    };
    assert_eq!((from, to, cost), (b, c, -2.0));
    assert_eq!(stats.edge_evaluations, 2);
    let err = Dijkstra::new(&lattice, EdgeWeights)
        .search(&a, GoalState(c))
        .unwrap_err();
    assert!(err.stats().is_some());
}

/// A metric over `usize` states that counts its calls and refuses the edge `0 → 1`.
#[derive(Debug, Default)]
struct Counting {
    calls: u64,
}

impl Metric<usize, f64> for Counting {
    fn cost(&mut self, from: &usize, to: &usize, edge: f64) -> Option<f64> {
        self.calls += 1;
        (!(*from == 0 && *to == 1)).then_some(edge)
    }
}

#[test]
fn impassable_edges_are_avoided() {
    // 0 → 1 (1) → 3 (1) is cheapest but 0 → 1 is refused by the metric; 0 → 2 (5) → 3 (5) is
    // the other route; 0 → 3 costs infinity, which means impassable. So: [0, 2, 3] at 10.
    let lattice = edge_list(&[
        (0, 1, 1.0),
        (1, 3, 1.0),
        (0, 2, 5.0),
        (2, 3, 5.0),
        (0, 3, f64::INFINITY),
    ]);
    let mut metric = Counting::default();
    let path = Dijkstra::new(&lattice, &mut metric)
        .search(&0, GoalState(3))
        .unwrap();
    assert_eq!(path.states, [0, 2, 3]);
    assert_eq!(path.cost, 10.0);
    assert_eq!(metric.calls, path.stats.edge_evaluations);
    // With CarriedCost, only the infinite edge is impassable: [0, 1, 3] at 2.
    let path = Dijkstra::new(&lattice, CarriedCost)
        .search(&0, GoalState(3))
        .unwrap();
    assert_eq!(path.states, [0, 1, 3]);
    assert_eq!(path.cost, 2.0);
    // Only the infinite edge leads to 4: no path.
    let lattice = edge_list(&[(0, 4, f64::INFINITY)]);
    let result = Dijkstra::new(&lattice, CarriedCost).search(&0, GoalState(4));
    assert!(
        matches!(result, Err(SearchError::NoPath { .. })),
        "{result:?}"
    );
}

#[test]
fn counters_match_the_calls_made() {
    // A 2-cycle 0 ⇄ 1 (cost 1 each way) whose goal 2 is unreachable. From 1, Dijkstra expands
    // 1 (evaluates 1 → 0), then 0, whose edge back to the expanded 1 is generated but not
    // evaluated: 2 expansions, 2 generated, 1 evaluation (Counting would refuse 0 → 1, but it
    // is never asked).
    let lattice = edge_list(&[(0, 1, 1.0), (1, 0, 1.0)]);
    let mut dijkstra = Dijkstra::new(&lattice, Counting::default());
    let Err(SearchError::NoPath { stats }) = dijkstra.search(&1, GoalState(2)) else {
        panic!("expected NoPath");
    };
    assert_eq!(
        (stats.expansions, stats.generated, stats.edge_evaluations),
        (2, 2, 1)
    );
    assert_eq!(dijkstra.metric().calls, 1);
    // A* with a consistent heuristic skips the same edge...
    let mut calls = 0u64;
    let heuristic = FnHeuristic::declared(
        |_: &usize| {
            calls += 1;
            0.0
        },
        Admissibility::Consistent,
    );
    let result = AStar::new(&lattice, CarriedCost, heuristic).search(&0, GoalState(2));
    let Err(SearchError::NoPath { stats }) = result else {
        panic!("expected NoPath, got {result:?}");
    };
    assert_eq!((stats.expansions, stats.edge_evaluations), (2, 1));
    // ... and evaluates the heuristic once per state reached: 0 and 1.
    assert_eq!(stats.heuristic_evaluations, 2);
    assert_eq!(calls, 2);
    // With a heuristic only declared admissible, it prices the edge back to 0 too (and finds
    // nothing cheaper than g = 0 there, so nothing is re-opened).
    let heuristic = FnHeuristic::declared(|_: &usize| 0.0, Admissibility::Admissible);
    let Err(SearchError::NoPath { stats }) =
        AStar::new(&lattice, CarriedCost, heuristic).search(&0, GoalState(2))
    else {
        panic!("expected NoPath");
    };
    assert_eq!(
        (stats.expansions, stats.edge_evaluations, stats.reopened),
        (2, 2, 0)
    );
}

// ---------------------------------------------------------------------------------------------
// Queues and determinism

/// The edges of a graph on which the cost to `t` improves `k` times before `t` is expanded.
///
/// Nodes: 0 = `s`, `1..=k` = `a[i]`, `k + 1` = `t`, `k + 2` = goal. `s → a[i]` costs `i`,
/// `a[i] → t` costs `3k − 2i` (so `t` is reached at `3k − i`, improving with each `a[i]`, which
/// are all expanded first since `i ≤ k < 2k`), and `t → goal` costs `10k`. With the lazy heap t has k entries, of which the k − 1
/// outdated ones (keys 2k + 1 ..= 3k − 1) are popped and skipped before the goal (key 12k).
fn decrease_key_edges(k: usize) -> Vec<(usize, usize, f64)> {
    let mut edges = Vec::new();
    let kf = k as f64;
    for i in 1..=k {
        edges.push((0, i, i as f64));
        edges.push((i, k + 1, 3.0 * kf - 2.0 * i as f64));
    }
    edges.push((k + 1, k + 2, 10.0 * kf));
    edges
}

#[test]
fn lazy_heap_has_stale_pops_and_decrease_key_has_none() {
    let k = 20;
    let edges = decrease_key_edges(k);
    let (goal, t) = (k + 2, k + 1);
    let hashed = edge_list(&edges);
    let mut graph = DiGraph::<(), f64>::new();
    let nodes: Vec<_> = (0..k + 3).map(|_| graph.add_node(())).collect();
    for &(u, v, w) in &edges {
        graph.add_edge(nodes[u], nodes[v], w);
    }
    let dense = GraphLattice::new(&graph);
    // s, a[k], t, goal at 2k + 10k = 12k; pushes: s, the k a[i], k times t, goal.
    let expected_states = vec![0, k, t, goal];
    let expected_cost = 12.0 * k as f64;
    let expected_pushes = 2 * k as u64 + 2;

    let mut results: Vec<(QueueKind, Path<usize>)> = Vec::new();
    for queue in QUEUES {
        let from_hashed = Dijkstra::new(&hashed, CarriedCost)
            .queue(queue)
            .search(&0, GoalState(goal))
            .unwrap();
        let from_astar = AStar::new(&hashed, CarriedCost, Zero)
            .queue(queue)
            .search(&0, GoalState(goal))
            .unwrap();
        let from_dense = Dijkstra::new(&dense, EdgeWeights)
            .queue(queue)
            .search(&nodes[0], GoalState(nodes[goal]))
            .unwrap();
        let from_dense = Path {
            states: from_dense.states.iter().map(|n| n.index()).collect(),
            cost: from_dense.cost,
            stats: from_dense.stats,
        };
        for path in [from_hashed, from_astar, from_dense] {
            assert_eq!(path.states, expected_states, "{queue:?}");
            assert_eq!(path.cost, expected_cost, "{queue:?}");
            assert_eq!(path.stats.heap_pushes, expected_pushes, "{queue:?}");
            let stale = match queue {
                // Both lazy: the binary heap, and the radix heap that `Auto` picks here.
                QueueKind::BinaryHeap | QueueKind::Auto => k as u64 - 1,
                _ => 0,
            };
            assert_eq!(path.stats.stale_pops, stale, "{queue:?}");
            results.push((queue, path));
        }
    }
    // Apart from the stale pops, the two queues did the same work.
    let (heap, dk): (Vec<_>, Vec<_>) = results
        .into_iter()
        .partition(|(queue, _)| *queue == QueueKind::BinaryHeap);
    for ((_, h), (_, d)) in heap.iter().zip(&dk) {
        let (mut hs, mut ds) = (without_elapsed(h.stats), without_elapsed(d.stats));
        hs.stale_pops = 0;
        ds.stale_pops = 0;
        assert_eq!(hs, ds);
        assert_eq!(h.states, d.states);
    }
}

#[test]
fn searches_are_deterministic() {
    let grid = Grid::new([60, 60], Neighbourhood::Full)
        .unwrap()
        .with_hashed_multipliers(5, 1.0..3.0)
        .unwrap();
    let (start, goal) = (grid.cell([0, 3]).unwrap(), grid.cell([57, 59]).unwrap());
    for queue in QUEUES {
        let run_dijkstra = || {
            Dijkstra::new(&grid, grid.metric())
                .queue(queue)
                .search(&start, GoalState(goal))
                .unwrap()
        };
        let run_astar = || {
            AStar::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
                .queue(queue)
                .weight(1.5)
                .search(&start, GoalState(goal))
                .unwrap()
        };
        let (a, b) = (run_dijkstra(), run_dijkstra());
        assert_eq!(a.states, b.states);
        assert_eq!(a.cost.to_bits(), b.cost.to_bits());
        assert_eq!(without_elapsed(a.stats), without_elapsed(b.stats));
        let (a, b) = (run_astar(), run_astar());
        assert_eq!(a.states, b.states);
        assert_eq!(a.cost.to_bits(), b.cost.to_bits());
        assert_eq!(without_elapsed(a.stats), without_elapsed(b.stats));

        // The same searcher, run twice, and a hashed lattice (discovery-order slots).
        let mut dijkstra = Dijkstra::new(&grid, grid.metric()).queue(queue);
        let (a, b) = (
            dijkstra.search(&start, GoalState(goal)).unwrap(),
            dijkstra.search(&start, GoalState(goal)).unwrap(),
        );
        assert_eq!(a.states, b.states);
        assert_eq!(without_elapsed(a.stats), without_elapsed(b.stats));
        let hashed = FnLattice::new(|c: &Cell| {
            let mut out = Vec::new();
            grid.successors(c, &mut out);
            out.into_iter()
                .filter_map(|(next, step)| grid.step_cost(step as usize, next).map(|w| (next, w)))
                .collect::<Vec<_>>()
        });
        let run_hashed = || {
            AStar::new(&hashed, CarriedCost, GridDistance::new(&grid, goal))
                .queue(queue)
                .search(&start, GoalState(goal))
                .unwrap()
        };
        let (a, b) = (run_hashed(), run_hashed());
        assert_eq!(a.states, b.states);
        assert_eq!(without_elapsed(a.stats), without_elapsed(b.stats));
        assert_relative_eq!(a.cost, run_dijkstra().cost, max_relative = 1e-12);
    }
}
