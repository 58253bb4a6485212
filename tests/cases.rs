//! Hand-built cases: errors, limits, edge cases of the lattices, grid geometry, the queues, and a
//! comparison with the `pathfinding` crate as a second independent oracle.
//!
//! Every expected value here is either derived by hand (the comment next to it says how) or
//! computed by an independent route (the `pathfinding` crate, a brute-force neighbour list).

#![cfg(feature = "petgraph")]
#![allow(
    clippy::float_cmp,
    reason = "costs compared exactly are sums of exactly representable values, derived by hand"
)]

use std::collections::BTreeSet;
use std::time::Duration;

use approx::assert_relative_eq;
use covplan::lattice::{
    Cell, EdgeWeights, GraphLattice, Grid, GridDistance, GridError, Neighbourhood,
};
use covplan::petgraph::graph::{DiGraph, NodeIndex, UnGraph};
use covplan::petgraph::stable_graph::StableDiGraph;
use covplan::search::{
    AStar, Admissibility, CarriedCost, Dijkstra, FnHeuristic, FnLattice, GoalState, Heuristic,
    Lattice, LimitKind, Limits, Metric, Path, QueueKind, SearchError, Stats, Zero, astar_fn,
    dijkstra_fn,
};
use ordered_float::OrderedFloat;

const QUEUES: [QueueKind; 3] = [
    QueueKind::BinaryHeap,
    QueueKind::DecreaseKey,
    QueueKind::Auto,
];

/// The unbounded line `n → n + 1` (cost 1) that never reaches its goal.
fn unbounded_line() -> FnLattice<u64, impl FnMut(&u64) -> [(u64, f64); 1]> {
    FnLattice::new(|&n: &u64| [(n + 1, 1.0)])
}

#[allow(
    clippy::trivially_copy_pass_by_ref,
    reason = "a goal predicate takes its state by reference"
)]
fn never(_: &u64) -> bool {
    false
}

/// A lattice from an explicit list of `(from, to, cost)` edges over `usize` states.
fn edge_list(
    edges: &[(usize, usize, f64)],
) -> FnLattice<usize, impl FnMut(&usize) -> Vec<(usize, f64)> + use<>> {
    let edges = edges.to_vec();
    FnLattice::new(move |&v: &usize| {
        edges
            .iter()
            .filter(|&&(from, _, _)| from == v)
            .map(|&(_, to, cost)| (to, cost))
            .collect()
    })
}

fn without_elapsed(mut stats: Stats) -> Stats {
    stats.elapsed = Duration::ZERO;
    stats
}

// ---------------------------------------------------------------------------------------------
// No path, start = goal

#[test]
fn unreachable_goal_gives_no_path_with_stats() {
    // a → b, c isolated. From a, exactly a and b are reachable, so both are expanded (2) and
    // a → b is the one edge generated and evaluated.
    let mut graph = DiGraph::<(), f64>::new();
    let [a, b, c] = [(); 3].map(|()| graph.add_node(()));
    graph.add_edge(a, b, 1.0);
    let lattice = GraphLattice::new(&graph);
    for queue in QUEUES {
        let dijkstra = Dijkstra::new(&lattice, EdgeWeights)
            .queue(queue)
            .search(&a, GoalState(c));
        let astar = AStar::new(&lattice, EdgeWeights, Zero)
            .queue(queue)
            .search(&a, GoalState(c));
        for result in [dijkstra, astar] {
            let Err(SearchError::NoPath { stats }) = result else {
                panic!("expected NoPath, got {result:?}");
            };
            assert_eq!(stats.expansions, 2);
            assert_eq!(stats.generated, 1);
            assert_eq!(stats.edge_evaluations, 1);
            let err = SearchError::<NodeIndex>::NoPath { stats };
            assert_eq!(err.stats(), Some(&stats));
        }
    }
    // Directed: b → a does not exist.
    let back = Dijkstra::new(&lattice, EdgeWeights).search(&b, GoalState(a));
    assert!(matches!(back, Err(SearchError::NoPath { .. })), "{back:?}");

    // The same on a hashed lattice: a ring of 5 states never reaches 7; all 5 are expanded.
    let ring = FnLattice::new(|&n: &u32| [((n + 1) % 5, 1.0)]);
    let result = Dijkstra::new(&ring, CarriedCost).search(&0, GoalState(7));
    let Err(SearchError::NoPath { stats }) = result else {
        panic!("expected NoPath, got {result:?}");
    };
    assert_eq!(stats.expansions, 5);
    let result = dijkstra_fn(&0u32, |&n| [((n + 1) % 5, 1.0)], |&n| n == 7);
    assert!(
        matches!(result, Err(SearchError::NoPath { .. })),
        "{result:?}"
    );
}

#[test]
fn start_equal_to_goal_is_free() {
    let grid = Grid::new([5, 5], Neighbourhood::Full).unwrap();
    let cell = grid.cell([2, 3]).unwrap();
    let mut graph = DiGraph::<(), f64>::new();
    let [a, b] = [(); 2].map(|()| graph.add_node(()));
    graph.add_edge(a, b, 1.0);
    graph.add_edge(a, a, 0.0);
    let lattice = GraphLattice::new(&graph);
    let line = unbounded_line();
    for queue in QUEUES {
        let paths = [
            Dijkstra::new(&grid, grid.metric())
                .queue(queue)
                .search(&cell, GoalState(cell))
                .map(|p| (p.states.len(), p.states[0] == cell, p.cost, p.stats))
                .map_err(|e| e.to_string()),
            AStar::new(&grid, grid.metric(), GridDistance::new(&grid, cell))
                .queue(queue)
                .search(&cell, GoalState(cell))
                .map(|p| (p.states.len(), p.states[0] == cell, p.cost, p.stats))
                .map_err(|e| e.to_string()),
            Dijkstra::new(&lattice, EdgeWeights)
                .queue(queue)
                .search(&a, GoalState(a))
                .map(|p| (p.states.len(), p.states[0] == a, p.cost, p.stats))
                .map_err(|e| e.to_string()),
            AStar::new(&lattice, EdgeWeights, Zero)
                .queue(queue)
                .weight(3.0)
                .search(&a, GoalState(a))
                .map(|p| (p.states.len(), p.states[0] == a, p.cost, p.stats))
                .map_err(|e| e.to_string()),
            Dijkstra::new(&line, CarriedCost)
                .queue(queue)
                .search(&4, GoalState(4))
                .map(|p| (p.states.len(), p.states[0] == 4, p.cost, p.stats))
                .map_err(|e| e.to_string()),
        ];
        for path in paths {
            let (len, at_start, cost, stats) = path.unwrap();
            assert_eq!(len, 1);
            assert!(at_start);
            assert_eq!(cost, 0.0);
            assert_eq!(stats.expansions, 0);
            assert_eq!(stats.edge_evaluations, 0);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Limits

#[test]
fn max_expansions_stops_an_unbounded_search() {
    let line = unbounded_line();
    for queue in QUEUES {
        for limit in [1, 7, 1000] {
            let dijkstra = Dijkstra::new(&line, CarriedCost)
                .queue(queue)
                .max_expansions(limit)
                .search(&0, never);
            let astar = AStar::new(&line, CarriedCost, Zero)
                .queue(queue)
                .max_expansions(limit)
                .search(&0, never);
            for result in [dijkstra, astar] {
                let Err(SearchError::ExpansionLimit { limit: l, stats }) = result else {
                    panic!("expected ExpansionLimit, got {result:?}");
                };
                assert_eq!(l, limit);
                assert_eq!(stats.expansions, limit);
                // Each expansion of the line generates exactly one successor.
                assert_eq!(stats.generated, limit);
            }
        }
    }
}

#[test]
fn max_expansions_allows_exactly_that_many() {
    // Reaching 10 from 0 on the line expands 0..=9: ten expansions, then 10 is popped as goal.
    let line = unbounded_line();
    let path = Dijkstra::new(&line, CarriedCost)
        .max_expansions(10)
        .search(&0, GoalState(10))
        .unwrap();
    assert_eq!(path.cost, 10.0);
    assert_eq!(path.stats.expansions, 10);
    let short = Dijkstra::new(&line, CarriedCost)
        .max_expansions(9)
        .search(&0, GoalState(10));
    assert!(
        matches!(short, Err(SearchError::ExpansionLimit { limit: 9, stats }) if stats.expansions == 9),
        "{short:?}"
    );
    let limits = Limits {
        max_expansions: Some(10),
        time_limit: None,
    };
    let path = AStar::new(&line, CarriedCost, Zero)
        .limits(limits)
        .search(&0, GoalState(10))
        .unwrap();
    assert_eq!(path.stats.expansions, 10);
}

#[test]
fn time_limit_stops_an_unbounded_search() {
    let limit = Duration::from_millis(20);
    let line = unbounded_line();
    let dijkstra = Dijkstra::new(&line, CarriedCost)
        .time_limit(limit)
        .search(&0, never);
    let astar = AStar::new(&line, CarriedCost, Zero)
        .time_limit(limit)
        .queue(QueueKind::DecreaseKey)
        .search(&0, never);
    for result in [dijkstra, astar] {
        let Err(SearchError::TimeLimit { limit: l, stats }) = result else {
            panic!("expected TimeLimit, got {result:?}");
        };
        assert_eq!(l, limit);
        assert!(stats.expansions > 0, "{stats:?}");
        assert!(stats.elapsed >= limit, "{stats:?}");
        // A generous bound on the overrun: the clock is read every 256 expansions.
        assert!(stats.elapsed < Duration::from_secs(5), "{stats:?}");
    }
}

#[test]
fn zero_limits_are_invalid() {
    let line = unbounded_line();
    let max = Dijkstra::new(&line, CarriedCost)
        .max_expansions(0)
        .search(&0, never);
    assert_eq!(
        max,
        Err(SearchError::InvalidLimit {
            limit: LimitKind::MaxExpansions
        })
    );
    let time = Dijkstra::new(&line, CarriedCost)
        .time_limit(Duration::ZERO)
        .search(&0, never);
    assert_eq!(
        time,
        Err(SearchError::InvalidLimit {
            limit: LimitKind::TimeLimit
        })
    );
    let max = AStar::new(&line, CarriedCost, Zero)
        .max_expansions(0)
        .search(&0, never);
    assert_eq!(
        max,
        Err(SearchError::InvalidLimit {
            limit: LimitKind::MaxExpansions
        })
    );
    let time = AStar::new(&line, CarriedCost, Zero)
        .limits(Limits {
            max_expansions: Some(5),
            time_limit: Some(Duration::ZERO),
        })
        .search(&0, never);
    assert_eq!(
        time,
        Err(SearchError::InvalidLimit {
            limit: LimitKind::TimeLimit
        })
    );
    // Rejected before any search ran: no stats.
    assert_eq!(time.unwrap_err().stats(), None);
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
// Heuristics and weights

#[test]
fn nan_and_negative_heuristic_values_are_invalid() {
    let line = unbounded_line();
    for bad in [f64::NAN, -1.0, f64::NEG_INFINITY] {
        // Bad at the start: the first evaluation fails, nothing expanded.
        let result = AStar::new(&line, CarriedCost, FnHeuristic::new(|_: &u64| bad))
            .search(&0, GoalState(3));
        let Err(SearchError::InvalidHeuristic {
            state,
            value,
            stats,
        }) = result
        else {
            panic!("expected InvalidHeuristic for {bad}, got {result:?}");
        };
        assert_eq!(state, 0);
        assert_eq!(value.to_bits(), bad.to_bits());
        assert_eq!((stats.heuristic_evaluations, stats.expansions), (1, 0));

        // Bad at 2 only: h(0), h(1) are fine, 0 and 1 are expanded, h(2) is the third call.
        for queue in QUEUES {
            let heuristic = FnHeuristic::declared(
                |&n: &u64| if n == 2 { bad } else { 0.0 },
                Admissibility::Consistent,
            );
            let result = AStar::new(&line, CarriedCost, heuristic)
                .queue(queue)
                .search(&0, GoalState(3));
            let Err(SearchError::InvalidHeuristic {
                state,
                value,
                stats,
            }) = result
            else {
                panic!("expected InvalidHeuristic for {bad}, got {result:?}");
            };
            assert_eq!(state, 2);
            assert_eq!(value.to_bits(), bad.to_bits());
            assert_eq!((stats.heuristic_evaluations, stats.expansions), (3, 2));
        }
    }
    // astar_fn reports it too.
    let result = astar_fn(&0u64, |&n| [(n + 1, 1.0)], |_| f64::NAN, |&n| n == 3);
    assert!(
        matches!(result, Err(SearchError::InvalidHeuristic { state: 0, .. })),
        "{result:?}"
    );
}

#[test]
fn infinite_heuristic_prunes_a_state() {
    // 0 → 1 (1) → 3 (1) and 0 → 2 (5) → 3 (5). Declaring h(1) = ∞ ("no goal beyond 1")
    // makes A* ignore 1: it returns [0, 2, 3] at 10 and never expands 1.
    let lattice = edge_list(&[(0, 1, 1.0), (1, 3, 1.0), (0, 2, 5.0), (2, 3, 5.0)]);
    let heuristic = FnHeuristic::declared(
        |&n: &usize| if n == 1 { f64::INFINITY } else { 0.0 },
        Admissibility::Admissible,
    );
    let path = AStar::new(&lattice, CarriedCost, heuristic)
        .search(&0, GoalState(3))
        .unwrap();
    assert_eq!(path.states, [0, 2, 3]);
    assert_eq!(path.cost, 10.0);
    assert_eq!(path.stats.expansions, 2); // 0 and 2
    // An infinite heuristic at the start: nothing is queued, no path.
    let result = AStar::new(
        &lattice,
        CarriedCost,
        FnHeuristic::new(|_: &usize| f64::INFINITY),
    )
    .search(&0, GoalState(3));
    assert!(
        matches!(result, Err(SearchError::NoPath { stats }) if stats.expansions == 0),
        "{result:?}"
    );
}

#[test]
fn invalid_weights_are_rejected() {
    let line = unbounded_line();
    for weight in [
        0.5,
        0.0,
        -1.0,
        0.999_999,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ] {
        let result = AStar::new(&line, CarriedCost, Zero)
            .weight(weight)
            .search(&0, GoalState(3));
        let Err(SearchError::InvalidWeight { weight: w }) = result else {
            panic!("expected InvalidWeight for {weight}, got {result:?}");
        };
        assert_eq!(w.to_bits(), weight.to_bits());
    }
    for weight in [1.0, 1.5, 1e6] {
        let path = AStar::new(&line, CarriedCost, Zero)
            .weight(weight)
            .search(&0, GoalState(3))
            .unwrap();
        assert_eq!(path.cost, 3.0);
    }
}

#[test]
fn admissible_heuristic_reopens_and_stays_optimal() {
    // 0=S, 1=A, 2=B, 3=C, 4=G. S → A (1), A → C (1), S → B (1), B → C (2), C → G (10).
    // Optimal: S A C G = 12. h(A) = 5 (admissible: h*(A) = 11) and 0 elsewhere, inconsistent
    // since h(A) > c(A, C) + h(C) = 1.
    // A* pops S (f 0), B (f 1), C via B (g 3, f 3) and expands it, then A (f 6), which finds
    // C at g 2: C is re-opened, expanded again, and G popped at 12.
    let lattice = edge_list(&[
        (0, 1, 1.0),
        (1, 3, 1.0),
        (0, 2, 1.0),
        (2, 3, 2.0),
        (3, 4, 10.0),
    ]);
    let h = |&n: &usize| if n == 1 { 5.0 } else { 0.0 };
    for queue in QUEUES {
        for admissibility in [Admissibility::Admissible, Admissibility::Unknown] {
            let path = AStar::new(
                &lattice,
                CarriedCost,
                FnHeuristic::declared(h, admissibility),
            )
            .queue(queue)
            .search(&0, GoalState(4))
            .unwrap();
            assert_eq!(path.states, [0, 1, 3, 4]);
            assert_eq!(path.cost, 12.0);
            assert_eq!(path.stats.reopened, 1);
            assert_eq!(path.stats.expansions, 5); // S, B, C, A, C again
        }
        // Declared consistent (a false promise), A* skips the edge into the expanded C and
        // returns S B C G = 13: the declaration is what the search relies on.
        let path = AStar::new(
            &lattice,
            CarriedCost,
            FnHeuristic::declared(h, Admissibility::Consistent),
        )
        .queue(queue)
        .search(&0, GoalState(4))
        .unwrap();
        assert_eq!(path.states, [0, 2, 3, 4]);
        assert_eq!(path.cost, 13.0);
        assert_eq!(path.stats.reopened, 0);
    }
    // astar_fn does not know the admissibility, so it re-opens too.
    let successors = |n: &usize| {
        let mut out = Vec::new();
        lattice.successors(n, &mut out);
        out
    };
    let path = astar_fn(&0usize, successors, h, |&n| n == 4).unwrap();
    assert_eq!((path.states, path.cost), (vec![0, 1, 3, 4], 12.0));
    assert_eq!(path.stats.reopened, 1);
}

/// A state whose `g` improves by less than the resolution of `f = g + h` must still be
/// expanded, whichever queue is used.
///
/// 0 → 1 (0.1), 1 → 2 (0.2), 0 → 2 (c1), 2 → 3 (1000); goal 3; h = 1000 at 2, 0 elsewhere
/// (exact, so consistent). With c1 the float just above 0.1 + 0.2, state 2 is first queued at
/// g = c1, then improved through 1 to g2 = 0.1 + 0.2 < c1, while f = g + 1000 rounds to the
/// same number for both. The optimal path is [0, 1, 2, 3] at g2 + 1000.
#[test]
fn improvement_below_the_resolution_of_f_is_kept() {
    let g2: f64 = 0.1 + 0.2;
    let c1 = f64::from_bits(g2.to_bits() + 1);
    assert!(c1 > g2);
    assert_eq!(
        c1 + 1000.0,
        g2 + 1000.0,
        "precondition: f rounds to the same value"
    );
    let lattice = edge_list(&[(0, 1, 0.1), (1, 2, 0.2), (0, 2, c1), (2, 3, 1000.0)]);
    let h = |&n: &usize| if n == 2 { 1000.0 } else { 0.0 };
    for queue in QUEUES {
        let result = AStar::new(
            &lattice,
            CarriedCost,
            FnHeuristic::declared(h, Admissibility::Consistent),
        )
        .queue(queue)
        .search(&0, GoalState(3));
        let path = result.unwrap_or_else(|e| panic!("{queue:?}: {e:?}"));
        assert_eq!(path.states, [0, 1, 2, 3], "{queue:?}");
        assert_eq!(path.cost, g2 + 1000.0, "{queue:?}");
    }
}

/// A lattice of the states `0..count` with a dense index that can be made to break its promises.
#[derive(Debug)]
struct Faulty {
    count: usize,
    /// The successor every state has.
    successor: u32,
    /// Whether `state_at` answers.
    invertible: bool,
}

impl Lattice for Faulty {
    type State = u32;
    type Edge = ();

    fn successors(&self, _: &u32, out: &mut Vec<(u32, ())>) {
        out.push((self.successor, ()));
    }
    fn index_count(&self) -> Option<usize> {
        Some(self.count)
    }
    fn index_of(&self, state: &u32) -> Option<usize> {
        let index = *state as usize;
        (index < self.count).then_some(index)
    }
    fn state_at(&self, index: usize) -> Option<u32> {
        (self.invertible && index < self.count).then_some(index as u32)
    }
}

/// Every edge costs 1.
#[derive(Clone, Copy, Debug)]
struct Unit;

impl Metric<u32, ()> for Unit {
    fn cost(&mut self, _: &u32, _: &u32, (): ()) -> Option<f64> {
        Some(1.0)
    }
}

#[test]
fn faulty_lattices_are_reported() {
    // Successor 5 of a lattice indexed 0..3.
    let lattice = Faulty {
        count: 3,
        successor: 5,
        invertible: true,
    };
    for queue in QUEUES {
        let result = Dijkstra::new(&lattice, Unit)
            .queue(queue)
            .search(&0, GoalState(2));
        assert_eq!(
            result,
            Err(SearchError::UnindexedSuccessor { from: 0, to: 5 })
        );
        let result = AStar::new(&lattice, Unit, Zero)
            .queue(queue)
            .search(&0, GoalState(2));
        assert_eq!(
            result,
            Err(SearchError::UnindexedSuccessor { from: 0, to: 5 })
        );
    }
    // `state_at` does not invert `index_of`: the first state popped (the start, index 1) has no
    // state.
    let lattice = Faulty {
        count: 3,
        successor: 2,
        invertible: false,
    };
    let result = Dijkstra::new(&lattice, Unit).search(&1, GoalState(2));
    assert_eq!(result, Err(SearchError::UnindexedState { index: 1 }));
    // More indices than the u32 slots can hold (rejected before anything is allocated).
    let lattice = Faulty {
        count: u32::MAX as usize,
        successor: 0,
        invertible: true,
    };
    let result = Dijkstra::new(&lattice, Unit).search(&0, GoalState(1));
    assert_eq!(
        result,
        Err(SearchError::LatticeTooLarge {
            count: u32::MAX as usize
        })
    );
    let m = result.unwrap_err().to_string();
    assert!(m.contains("at most 2^32 - 2"), "{m}");
}

// ---------------------------------------------------------------------------------------------
// Starts outside the lattice, petgraph graphs

#[test]
fn start_outside_the_lattice_is_rejected() {
    // A 10 × 10 grid has cells 0..100.
    let grid = Grid::new([10, 10], Neighbourhood::Orthogonal).unwrap();
    let goal = grid.cell([0, 0]).unwrap();
    for outside in [Cell(100), Cell(u32::MAX)] {
        let result = Dijkstra::new(&grid, grid.metric()).search(&outside, GoalState(goal));
        assert_eq!(
            result,
            Err(SearchError::StartNotInLattice { start: outside })
        );
        let result = AStar::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
            .queue(QueueKind::DecreaseKey)
            .search(&outside, GoalState(goal));
        assert_eq!(
            result,
            Err(SearchError::StartNotInLattice { start: outside })
        );
    }
    assert!(!grid.contains(&Cell(100)));
    assert!(grid.contains(&Cell(99)));

    // A petgraph graph of 3 nodes has indices 0..3.
    let mut graph = DiGraph::<(), f64>::new();
    let [a, _, _] = [(); 3].map(|()| graph.add_node(()));
    let lattice = GraphLattice::new(&graph);
    for outside in [NodeIndex::new(3), NodeIndex::new(1000)] {
        let result = Dijkstra::new(&lattice, EdgeWeights).search(&outside, GoalState(a));
        assert_eq!(
            result,
            Err(SearchError::StartNotInLattice { start: outside })
        );
        let result = AStar::new(&lattice, EdgeWeights, Zero).search(&outside, GoalState(a));
        assert_eq!(
            result,
            Err(SearchError::StartNotInLattice { start: outside })
        );
    }

    // A node removed from a StableGraph is no longer a state, though its index is in range.
    let mut stable = StableDiGraph::<(), f64>::new();
    let [a, b, c] = [(); 3].map(|()| stable.add_node(()));
    stable.add_edge(a, b, 1.0);
    stable.add_edge(b, c, 1.0);
    stable.remove_node(b);
    let lattice = GraphLattice::new(&stable);
    assert_eq!(lattice.index_count(), Some(3));
    assert!(!lattice.contains(&b));
    let result = Dijkstra::new(&lattice, EdgeWeights).search(&b, GoalState(c));
    assert_eq!(result, Err(SearchError::StartNotInLattice { start: b }));
    let result = AStar::new(&lattice, EdgeWeights, Zero).search(&b, GoalState(c));
    assert_eq!(result, Err(SearchError::StartNotInLattice { start: b }));
    assert_eq!(result.unwrap_err().stats(), None);
}

#[test]
fn undirected_graph_is_searched_both_ways() {
    // a - b (1), b - c (2), a - c (5): the cheapest route either way is through b, at 3.
    let mut graph = UnGraph::<(), f64>::new_undirected();
    let [a, b, c] = [(); 3].map(|()| graph.add_node(()));
    graph.extend_with_edges([(a, b, 1.0), (b, c, 2.0), (a, c, 5.0)]);
    let lattice = GraphLattice::new(&graph);
    for queue in QUEUES {
        let forward = Dijkstra::new(&lattice, EdgeWeights)
            .queue(queue)
            .search(&a, GoalState(c))
            .unwrap();
        assert_eq!((forward.states, forward.cost), (vec![a, b, c], 3.0));
        let backward = Dijkstra::new(&lattice, EdgeWeights)
            .queue(queue)
            .search(&c, GoalState(a))
            .unwrap();
        assert_eq!((backward.states, backward.cost), (vec![c, b, a], 3.0));
        let backward = AStar::new(&lattice, EdgeWeights, Zero)
            .queue(queue)
            .search(&c, GoalState(a))
            .unwrap();
        assert_eq!((backward.states, backward.cost), (vec![c, b, a], 3.0));
    }
    // Each node's successors are its neighbours, whichever end of the edge it was added as.
    let mut out = Vec::new();
    lattice.successors(&c, &mut out);
    let neighbours: BTreeSet<_> = out.iter().map(|&(n, _)| n).collect();
    assert_eq!(neighbours, BTreeSet::from([a, b]));
}

#[test]
fn stable_graph_with_removed_nodes_still_works() {
    // a → b (1) → end (1) is cheapest (2); a → c (2) → d (2) → end (2) costs 6.
    let mut stable = StableDiGraph::<(), f64>::new();
    let [a, b, c, d, end] = [(); 5].map(|()| stable.add_node(()));
    stable.extend_with_edges([
        (a, b, 1.0),
        (b, end, 1.0),
        (a, c, 2.0),
        (c, d, 2.0),
        (d, end, 2.0),
    ]);
    {
        let lattice = GraphLattice::new(&stable);
        let path = Dijkstra::new(&lattice, EdgeWeights)
            .search(&a, GoalState(end))
            .unwrap();
        assert_eq!((path.states, path.cost), (vec![a, b, end], 2.0));
    }
    // Removing b leaves a hole at index 1; the others keep their indices.
    stable.remove_node(b);
    let lattice = GraphLattice::new(&stable);
    assert_eq!(lattice.index_count(), Some(5));
    assert_eq!(lattice.index_of(&b), None);
    assert_eq!(lattice.state_at(1), None);
    assert_eq!(lattice.index_of(&end), Some(4));
    assert_eq!(lattice.state_at(4), Some(end));
    for queue in QUEUES {
        let path = Dijkstra::new(&lattice, EdgeWeights)
            .queue(queue)
            .search(&a, GoalState(end))
            .unwrap();
        assert_eq!((path.states, path.cost), (vec![a, c, d, end], 6.0));
        let path = AStar::new(&lattice, EdgeWeights, Zero)
            .queue(queue)
            .search(&a, GoalState(end))
            .unwrap();
        assert_eq!((path.states, path.cost), (vec![a, c, d, end], 6.0));
        // The removed node as a goal is simply unreachable; a, c, d, end are all expanded.
        let result = Dijkstra::new(&lattice, EdgeWeights)
            .queue(queue)
            .search(&a, GoalState(b));
        assert!(
            matches!(result, Err(SearchError::NoPath { stats }) if stats.expansions == 4),
            "{result:?}"
        );
    }
    // A node added after the removal may reuse the hole; it is then a state again.
    let fresh = stable.add_node(());
    stable.add_edge(a, fresh, 0.5);
    stable.add_edge(fresh, end, 0.5);
    let lattice = GraphLattice::new(&stable);
    let path = Dijkstra::new(&lattice, EdgeWeights)
        .search(&a, GoalState(end))
        .unwrap();
    assert_eq!((path.states, path.cost), (vec![a, fresh, end], 1.0));
}

#[test]
fn integer_edge_weights_work() {
    // EdgeWeights takes any weight convertible to f64: u32 here. a → b → c (2 + 3) beats
    // a → c (6).
    let mut graph = DiGraph::<(), u32>::new();
    let [a, b, c] = [(); 3].map(|()| graph.add_node(()));
    graph.extend_with_edges([(a, b, 2), (b, c, 3), (a, c, 6)]);
    let lattice = GraphLattice::new(&graph);
    let path = Dijkstra::new(&lattice, EdgeWeights)
        .search(&a, GoalState(c))
        .unwrap();
    assert_eq!((path.states, path.cost), (vec![a, b, c], 5.0));
}

// ---------------------------------------------------------------------------------------------
// Grids

fn successor_count<const D: usize>(grid: &Grid<D>, coords: [u32; D]) -> usize {
    let mut out = Vec::new();
    grid.successors(&grid.cell(coords).unwrap(), &mut out);
    out.len()
}

#[test]
fn grid_successor_counts() {
    // 2-D, 8-connected: all 8 around an interior cell, 3 at a corner, 5 on an edge.
    let full = Grid::new([5, 6], Neighbourhood::Full).unwrap();
    assert_eq!(successor_count(&full, [2, 3]), 8);
    for corner in [[0, 0], [4, 0], [0, 5], [4, 5]] {
        assert_eq!(successor_count(&full, corner), 3, "corner {corner:?}");
    }
    for edge in [[0, 2], [4, 3], [2, 0], [1, 5]] {
        assert_eq!(successor_count(&full, edge), 5, "edge {edge:?}");
    }
    // 2-D, 4-connected: 4 inside, 2 at a corner, 3 on an edge.
    let orth = Grid::new([5, 6], Neighbourhood::Orthogonal).unwrap();
    assert_eq!(successor_count(&orth, [2, 3]), 4);
    for corner in [[0, 0], [4, 0], [0, 5], [4, 5]] {
        assert_eq!(successor_count(&orth, corner), 2, "corner {corner:?}");
    }
    assert_eq!(successor_count(&orth, [0, 2]), 3);
    // 3-D, 26-connected: 26 inside, 7 at a corner (2³ − 1), 17 on a face (3² · 2 − 1), 11 on an
    // edge (3 · 2 · 2 − 1).
    let full3 = Grid::new([4, 4, 4], Neighbourhood::Full).unwrap();
    assert_eq!(successor_count(&full3, [1, 2, 1]), 26);
    for corner in [[0, 0, 0], [3, 3, 3], [0, 3, 0], [3, 0, 3]] {
        assert_eq!(successor_count(&full3, corner), 7, "corner {corner:?}");
    }
    assert_eq!(successor_count(&full3, [0, 1, 2]), 17);
    assert_eq!(successor_count(&full3, [0, 0, 2]), 11);
    // 3-D, 6-connected.
    let orth3 = Grid::new([4, 4, 4], Neighbourhood::Orthogonal).unwrap();
    assert_eq!(successor_count(&orth3, [1, 2, 1]), 6);
    assert_eq!(successor_count(&orth3, [0, 0, 0]), 3);
    // Steps: 3^D − 1 and 2·D of them.
    assert_eq!(full3.steps().len(), 26);
    assert_eq!(orth3.steps().len(), 6);
    // A single cell has no successors; an axis of length 1 is flat.
    let single = Grid::new([1, 1], Neighbourhood::Full).unwrap();
    assert_eq!(successor_count(&single, [0, 0]), 0);
    let flat = Grid::new([1, 5], Neighbourhood::Full).unwrap();
    assert_eq!(successor_count(&flat, [0, 2]), 2);
}

/// The successors of every cell are exactly the in-grid cells at Chebyshev (full) or Manhattan
/// (orthogonal) distance 1, each once, with edge costs `sqrt(axes changed) × multiplier`.
fn check_neighbours_brute_force<const D: usize>(dims: [u32; D], neighbourhood: Neighbourhood) {
    let grid = Grid::new(dims, neighbourhood)
        .unwrap()
        .with_hashed_multipliers(3, 0.5..2.0)
        .unwrap();
    let mut metric = grid.metric();
    let mut out = Vec::new();
    for index in 0..grid.len() as u32 {
        let cell = Cell(index);
        let here = grid.coords(cell);
        assert_eq!(grid.cell(here), Some(cell));
        out.clear();
        grid.successors(&cell, &mut out);
        let got: Vec<_> = out.iter().map(|&(c, _)| c).collect();
        let unique: BTreeSet<_> = got.iter().copied().collect();
        assert_eq!(unique.len(), got.len(), "duplicate successor of {here:?}");
        let expected: BTreeSet<_> = (0..grid.len() as u32)
            .map(Cell)
            .filter(|&other| {
                let there = grid.coords(other);
                let diffs: Vec<u32> = (0..D).map(|a| here[a].abs_diff(there[a])).collect();
                let changed = diffs.iter().filter(|&&d| d > 0).count();
                match neighbourhood {
                    Neighbourhood::Full => changed > 0 && diffs.iter().all(|&d| d <= 1),
                    _ => diffs.iter().sum::<u32>() == 1,
                }
            })
            .collect();
        assert_eq!(unique, expected, "successors of {here:?} in {dims:?}");
        for &(next, step) in &out {
            let there = grid.coords(next);
            let changed = (0..D).filter(|&a| here[a] != there[a]).count();
            let cost = metric.cost(&cell, &next, step).unwrap();
            assert_relative_eq!(
                cost,
                (changed as f64).sqrt() * grid.multiplier(next).unwrap(),
                max_relative = 1e-15
            );
            // The metric's estimate is a lower bound.
            assert!(metric.estimate(&cell, &next, step) <= cost);
        }
    }
}

#[test]
fn grid_successors_match_brute_force() {
    check_neighbours_brute_force([7], Neighbourhood::Full);
    check_neighbours_brute_force([7], Neighbourhood::Orthogonal);
    check_neighbours_brute_force([5, 4], Neighbourhood::Full);
    check_neighbours_brute_force([5, 4], Neighbourhood::Orthogonal);
    check_neighbours_brute_force([1, 4], Neighbourhood::Full);
    check_neighbours_brute_force([4, 3, 3], Neighbourhood::Full);
    check_neighbours_brute_force([4, 3, 3], Neighbourhood::Orthogonal);
    check_neighbours_brute_force([3, 2, 2, 3], Neighbourhood::Full);
}

#[test]
fn obstacles_force_a_detour() {
    // A 5 × 5 grid with a wall at x = 2, y = 0..=3 (infinite multipliers); the only way from
    // (0, 0) to (4, 0) is through the gap at (2, 4).
    let wall = |x: u32, y: u32| x == 2 && y <= 3;
    for (neighbourhood, expected) in [
        // 4-connected: (0,0) → (2,4) is 2 + 4 = 6 steps, (2,4) → (4,0) another 6.
        (Neighbourhood::Orthogonal, 12.0),
        // 8-connected: each half has coordinate differences (2, 4): 2 diagonal and 2 straight
        // steps, so 2·(2√2 + 2).
        (Neighbourhood::Full, 4.0 * 2f64.sqrt() + 4.0),
    ] {
        let plain = Grid::new([5, 5], neighbourhood).unwrap();
        let multipliers = (0..plain.len() as u32)
            .map(|i| {
                let [x, y] = plain.coords(Cell(i));
                if wall(x, y) { f64::INFINITY } else { 1.0 }
            })
            .collect();
        let grid = plain.with_multipliers(multipliers).unwrap();
        let (start, goal) = (grid.cell([0, 0]).unwrap(), grid.cell([4, 0]).unwrap());
        for queue in QUEUES {
            let dijkstra = Dijkstra::new(&grid, grid.metric())
                .queue(queue)
                .search(&start, GoalState(goal))
                .unwrap();
            let astar = AStar::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
                .queue(queue)
                .search(&start, GoalState(goal))
                .unwrap();
            for path in [dijkstra, astar] {
                assert_relative_eq!(path.cost, expected, max_relative = 1e-12);
                assert!(path.states.contains(&grid.cell([2, 4]).unwrap()));
                for &cell in &path.states {
                    let [x, y] = grid.coords(cell);
                    assert!(!wall(x, y), "path through the obstacle at ({x}, {y})");
                }
            }
        }
        // Without the wall the straight line costs 4.
        let open = Grid::new([5, 5], neighbourhood).unwrap();
        assert_eq!(dijkstra_cost(&open, start, goal), 4.0);
    }
    // A goal walled in on all sides is unreachable.
    let plain = Grid::new([5, 5], Neighbourhood::Full).unwrap();
    let multipliers = (0..plain.len() as u32)
        .map(|i| {
            let [x, y] = plain.coords(Cell(i));
            let ring = x.abs_diff(3) <= 1 && y.abs_diff(3) <= 1 && (x, y) != (3, 3);
            if ring { f64::INFINITY } else { 1.0 }
        })
        .collect();
    let grid = plain.with_multipliers(multipliers).unwrap();
    let goal = grid.cell([3, 3]).unwrap();
    let result = AStar::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
        .search(&grid.cell([0, 0]).unwrap(), GoalState(goal));
    assert!(
        matches!(result, Err(SearchError::NoPath { .. })),
        "{result:?}"
    );
}

fn dijkstra_cost<const D: usize>(grid: &Grid<D>, start: Cell, goal: Cell) -> f64 {
    Dijkstra::new(grid, grid.metric())
        .search(&start, GoalState(goal))
        .unwrap()
        .cost
}

/// Some cells of `grid`: its corners, its centre and a few others.
fn sample_cells<const D: usize>(grid: &Grid<D>) -> Vec<Cell> {
    let dims = grid.dims();
    let mut cells = Vec::new();
    for corner in 0..1u32 << D {
        let coords = std::array::from_fn(|a| {
            if (corner >> a) & 1 == 1 {
                dims[a] - 1
            } else {
                0
            }
        });
        cells.push(grid.cell(coords).unwrap());
    }
    cells.push(grid.cell(std::array::from_fn(|a| dims[a] / 2)).unwrap());
    cells.push(
        grid.cell(std::array::from_fn(|a| (a as u32 * 7 + 1) % dims[a]))
            .unwrap(),
    );
    cells.push(
        grid.cell(std::array::from_fn(|a| (a as u32 * 3 + 2) % dims[a]))
            .unwrap(),
    );
    cells
}

/// `integral`: every cost is a whole number (unit multipliers, orthogonal moves).
fn check_exact<const D: usize>(grid: &Grid<D>, integral: bool) {
    let cells = sample_cells(grid);
    for &start in &cells {
        for &goal in &cells {
            let mut h = GridDistance::new(grid, goal);
            let cost = dijkstra_cost(grid, start, goal);
            assert_relative_eq!(
                h.estimate(&start),
                cost,
                epsilon = 1e-12,
                max_relative = 1e-12
            );
            let path = AStar::new(grid, grid.metric(), h)
                .search(&start, GoalState(goal))
                .unwrap();
            assert_relative_eq!(path.cost, cost, epsilon = 1e-12, max_relative = 1e-12);
            if integral {
                // Exact in integers, so f is the same along every optimal path, and A* (which
                // breaks ties toward the larger g) expands only the path it returns.
                assert_eq!(path.stats.expansions as usize, path.states.len() - 1);
            }
        }
    }
}

#[test]
fn grid_distance_is_exact_on_uniform_grids() {
    check_exact(
        &Grid::new([12, 9], Neighbourhood::Orthogonal).unwrap(),
        true,
    );
    check_exact(&Grid::new([12, 9], Neighbourhood::Full).unwrap(), false);
    check_exact(&Grid::new([6, 5, 4], Neighbourhood::Full).unwrap(), false);
    check_exact(
        &Grid::new([6, 5, 4], Neighbourhood::Orthogonal).unwrap(),
        true,
    );
    // All multipliers equal but not 1: still exact.
    let grid = Grid::new([7, 6, 5], Neighbourhood::Full).unwrap();
    let scaled = grid.with_multipliers(vec![2.5; 7 * 6 * 5]).unwrap();
    check_exact(&scaled, false);
    // A hand-derived value: (0,0,0) → (5,3,1) has sorted differences 5 ≥ 3 ≥ 1, so 1 triple
    // diagonal, 2 double diagonals and 2 straight steps: √3 + 2√2 + 2.
    let grid = Grid::new([6, 5, 4], Neighbourhood::Full).unwrap();
    let (a, b) = (grid.cell([0, 0, 0]).unwrap(), grid.cell([5, 3, 1]).unwrap());
    let expected = 3f64.sqrt() + 2.0 * 2f64.sqrt() + 2.0;
    assert_relative_eq!(grid.lattice_distance(a, b), expected, max_relative = 1e-15);
    assert_relative_eq!(dijkstra_cost(&grid, a, b), expected, max_relative = 1e-12);
}

fn check_consistent<const D: usize>(grid: &Grid<D>) {
    let mut metric = grid.metric();
    let mut out = Vec::new();
    for goal in sample_cells(grid) {
        let mut h = GridDistance::new(grid, goal);
        assert!(h.admissibility().is_consistent());
        assert_eq!(h.estimate(&goal), 0.0);
        for index in 0..grid.len() as u32 {
            let u = Cell(index);
            out.clear();
            grid.successors(&u, &mut out);
            for &(v, step) in &out {
                let Some(cost) = metric.cost(&u, &v, step) else {
                    continue;
                };
                let (hu, hv) = (h.estimate(&u), h.estimate(&v));
                assert!(
                    hu <= cost + hv + 1e-12,
                    "inconsistent at {:?} -> {:?}: {hu} > {cost} + {hv}",
                    grid.coords(u),
                    grid.coords(v)
                );
            }
        }
        for start in sample_cells(grid) {
            let cost = dijkstra_cost(grid, start, goal);
            assert!(
                h.estimate(&start) <= cost + 1e-12,
                "inadmissible at {start:?}"
            );
            // So A* is optimal there.
            let path = AStar::new(grid, grid.metric(), h)
                .search(&start, GoalState(goal))
                .unwrap();
            assert_relative_eq!(path.cost, cost, epsilon = 1e-12, max_relative = 1e-12);
        }
    }
}

#[test]
fn grid_distance_is_consistent_and_admissible_on_hashed_terrain() {
    for seed in [1, 2] {
        for neighbourhood in [Neighbourhood::Full, Neighbourhood::Orthogonal] {
            let grid = Grid::new([6, 5, 4], neighbourhood)
                .unwrap()
                .with_hashed_multipliers(seed, 0.25..3.0)
                .unwrap();
            check_consistent(&grid);
            let grid = Grid::new([15, 11], neighbourhood)
                .unwrap()
                .with_hashed_multipliers(seed, 1.0..2.0)
                .unwrap();
            check_consistent(&grid);
        }
    }
}

#[test]
fn hashed_multipliers_are_reproducible_and_in_range() {
    let make = |seed| {
        Grid::new([20, 20], Neighbourhood::Full)
            .unwrap()
            .with_hashed_multipliers(seed, 1.5..4.0)
            .unwrap()
    };
    let (a, b, c) = (make(9), make(9), make(10));
    let cells = || (0..400).map(Cell);
    assert_eq!(a.multiplier(Cell(400)), None, "outside the grid");
    assert!(cells().all(|cell| (1.5..4.0).contains(&a.multiplier(cell).unwrap())));
    assert!(cells().all(|cell| a.multiplier(cell) == b.multiplier(cell)));
    assert!(cells().any(|cell| a.multiplier(cell) != c.multiplier(cell)));
    let min = cells()
        .map(|cell| a.multiplier(cell).unwrap())
        .fold(f64::INFINITY, f64::min);
    assert_eq!(a.min_multiplier(), min);
}

#[test]
fn grid_errors() {
    assert_eq!(
        Grid::new([0, 5], Neighbourhood::Full).unwrap_err(),
        GridError::EmptyAxis { axis: 0 }
    );
    assert_eq!(
        Grid::new([5, 4, 0], Neighbourhood::Orthogonal).unwrap_err(),
        GridError::EmptyAxis { axis: 2 }
    );
    assert_eq!(
        Grid::<0>::new([], Neighbourhood::Full).unwrap_err(),
        GridError::NoAxes
    );
    // 2^16 · 2^16 = 2^32 cells, more than the 2^32 − 2 allowed.
    assert_eq!(
        Grid::new([65_536, 65_536], Neighbourhood::Orthogonal).unwrap_err(),
        GridError::TooLarge { cells: 1 << 32 }
    );
    assert_eq!(
        Grid::new([1; 11], Neighbourhood::Full).unwrap_err(),
        GridError::TooManyDimensions { dimensions: 11 }
    );
    assert!(Grid::new([1; 11], Neighbourhood::Orthogonal).is_ok());

    let grid = || Grid::new([5, 5], Neighbourhood::Full).unwrap();
    assert_eq!(
        grid().with_multipliers(vec![1.0; 24]).unwrap_err(),
        GridError::MultiplierCount {
            cells: 25,
            given: 24
        }
    );
    assert_eq!(
        grid().with_multipliers(vec![1.0; 26]).unwrap_err(),
        GridError::MultiplierCount {
            cells: 25,
            given: 26
        }
    );
    let mut multipliers = vec![1.0; 25];
    multipliers[7] = f64::NAN;
    let err = grid().with_multipliers(multipliers).unwrap_err();
    assert!(
        matches!(err, GridError::InvalidMultiplier { cell: 7, value } if value.is_nan()),
        "{err:?}"
    );
    let mut multipliers = vec![1.0; 25];
    multipliers[24] = -0.5;
    assert_eq!(
        grid().with_multipliers(multipliers).unwrap_err(),
        GridError::InvalidMultiplier {
            cell: 24,
            value: -0.5
        }
    );
    // Zero and infinite multipliers are allowed (free cells and obstacles).
    let mut multipliers = vec![0.0; 25];
    multipliers[3] = f64::INFINITY;
    assert!(grid().with_multipliers(multipliers).is_ok());

    for (start, end) in [
        (2.0, 1.0),
        (1.0, 1.0),
        (-1.0, 1.0),
        (0.0, f64::INFINITY),
        (f64::NAN, 1.0),
        (0.0, f64::NAN),
    ] {
        let err = grid().with_hashed_multipliers(1, start..end).unwrap_err();
        assert!(
            matches!(err, GridError::InvalidRange { start: s, end: e }
                if s.to_bits() == start.to_bits() && e.to_bits() == end.to_bits()),
            "{start}..{end}: {err:?}"
        );
    }
    assert!(grid().with_hashed_multipliers(1, 0.0..1e-9).is_ok());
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

// ---------------------------------------------------------------------------------------------
// Messages

#[test]
fn error_messages_say_what_to_fix() {
    let stats = Stats::default();
    let message = |e: SearchError<u32>| e.to_string();

    let m = message(SearchError::InvalidCost {
        from: 3,
        to: 4,
        cost: -1.0,
        stats,
    });
    assert!(m.contains("non-negative"), "{m}");
    assert!(
        m.contains('3') && m.contains('4') && m.contains("-1"),
        "{m}"
    );
    assert!(m.contains("None"), "{m}");
    let m = message(SearchError::InvalidHeuristic {
        state: 9,
        value: f64::NAN,
        stats,
    });
    assert!(
        m.contains("non-negative") && m.contains("NaN") && m.contains('9'),
        "{m}"
    );
    assert!(m.contains("infinity"), "{m}");
    let m = message(SearchError::InvalidWeight { weight: 0.5 });
    assert!(m.contains("0.5") && m.contains("at least 1"), "{m}");
    let m = message(SearchError::InvalidLimit {
        limit: LimitKind::MaxExpansions,
    });
    assert!(m.contains("max_expansions") && m.contains("None"), "{m}");
    let m = message(SearchError::InvalidLimit {
        limit: LimitKind::TimeLimit,
    });
    assert!(m.contains("time_limit") && m.contains("None"), "{m}");
    let m = message(SearchError::ExpansionLimit { limit: 77, stats });
    assert!(
        m.contains("77") && m.contains("raise `max_expansions`"),
        "{m}"
    );
    let m = message(SearchError::TimeLimit {
        limit: Duration::from_millis(20),
        stats,
    });
    assert!(
        m.contains("20ms") && m.contains("raise `time_limit`"),
        "{m}"
    );
    let m = message(SearchError::StartNotInLattice { start: 123 });
    assert!(m.contains("123") && m.contains("not a state"), "{m}");
    let m = message(SearchError::NoPath { stats });
    assert!(m.contains("no path"), "{m}");

    // A real error, not just a constructed one.
    let result = dijkstra_fn(&0u32, |&n| [(n + 1, f64::NAN)], |&n| n == 3);
    let m = result.unwrap_err().to_string();
    assert!(
        m.contains("NaN") && m.contains("0 -> 1") && m.contains("non-negative"),
        "{m}"
    );

    let m = GridError::EmptyAxis { axis: 1 }.to_string();
    assert!(
        m.contains("axis 1") && m.contains("at least one cell"),
        "{m}"
    );
    let m = GridError::MultiplierCount {
        cells: 25,
        given: 24,
    }
    .to_string();
    assert!(m.contains("24") && m.contains("25"), "{m}");
    let m = GridError::InvalidMultiplier {
        cell: 7,
        value: -0.5,
    }
    .to_string();
    assert!(m.contains("non-negative") && m.contains("infinite"), "{m}");
    let m = GridError::InvalidRange {
        start: 2.0,
        end: 1.0,
    }
    .to_string();
    assert!(m.contains("0 <= start < end < infinity"), "{m}");
}

// ---------------------------------------------------------------------------------------------
// The pathfinding crate as a second oracle

type PfCost = OrderedFloat<f64>;

fn pf_successors<const D: usize>(grid: &Grid<D>, cell: Cell) -> Vec<(Cell, PfCost)> {
    let mut out = Vec::new();
    grid.successors(&cell, &mut out);
    out.into_iter()
        .filter_map(|(next, step)| {
            grid.step_cost(step as usize, next)
                .map(|cost| (next, OrderedFloat(cost)))
        })
        .collect()
}

fn check_against_pathfinding<const D: usize>(grid: &Grid<D>, pairs: &[([u32; D], [u32; D])]) {
    for &(from, to) in pairs {
        let (start, goal) = (grid.cell(from).unwrap(), grid.cell(to).unwrap());
        let pf_dijkstra =
            pathfinding::prelude::dijkstra(&start, |&c| pf_successors(grid, c), |&c| c == goal);
        let pf_astar = pathfinding::prelude::astar(
            &start,
            |&c| pf_successors(grid, c),
            |c| OrderedFloat(GridDistance::new(grid, goal).estimate(c)),
            |&c| c == goal,
        );
        let ours = [
            Dijkstra::new(grid, grid.metric()).search(&start, GoalState(goal)),
            AStar::new(grid, grid.metric(), GridDistance::new(grid, goal))
                .queue(QueueKind::DecreaseKey)
                .search(&start, GoalState(goal)),
        ];
        for result in ours {
            match (&pf_dijkstra, result) {
                (Some((_, expected)), Ok(path)) => {
                    assert_relative_eq!(path.cost, expected.0, max_relative = 1e-12);
                    let (_, astar_cost) = pf_astar.as_ref().unwrap();
                    assert_relative_eq!(path.cost, astar_cost.0, max_relative = 1e-12);
                }
                (None, Err(SearchError::NoPath { .. })) => assert!(pf_astar.is_none()),
                (expected, got) => {
                    panic!("{from:?} -> {to:?}: pathfinding {expected:?}, covplan {got:?}")
                }
            }
        }
    }
}

#[test]
fn pathfinding_crate_agrees_on_grids() {
    let grid = Grid::new([40, 30], Neighbourhood::Full)
        .unwrap()
        .with_hashed_multipliers(11, 1.0..3.0)
        .unwrap();
    check_against_pathfinding(
        &grid,
        &[
            ([0, 0], [39, 29]),
            ([39, 0], [0, 29]),
            ([5, 17], [33, 2]),
            ([20, 15], [20, 15]),
        ],
    );
    // 4-connected with random obstacles (about a quarter of the cells).
    let plain = Grid::new([30, 30], Neighbourhood::Orthogonal).unwrap();
    let hashed = plain.clone().with_hashed_multipliers(4, 0.0..4.0).unwrap();
    let multipliers = (0..plain.len() as u32)
        .map(|i| {
            let m = hashed.multiplier(Cell(i)).unwrap();
            if m < 1.0 && i != 0 && i != 899 {
                f64::INFINITY
            } else {
                m
            }
        })
        .collect();
    let grid = plain.with_multipliers(multipliers).unwrap();
    check_against_pathfinding(
        &grid,
        &[([0, 0], [29, 29]), ([3, 25], [26, 4]), ([14, 0], [14, 29])],
    );
    // 3-D, 26-connected.
    let grid = Grid::new([10, 9, 8], Neighbourhood::Full)
        .unwrap()
        .with_hashed_multipliers(2, 0.5..2.0)
        .unwrap();
    check_against_pathfinding(&grid, &[([0, 0, 0], [9, 8, 7]), ([9, 0, 3], [1, 8, 0])]);
}

#[test]
fn cells_and_steps_of_another_grid_are_not_priced() {
    // A metric of a 3 x 3 grid asked about a cell and a step that only a larger grid has: no
    // panic, and the edge cannot be traversed.
    let small = Grid::new([3, 3], Neighbourhood::Full).unwrap();
    let outside = Cell(9);
    assert_eq!(small.multiplier(outside), None);
    assert_eq!(small.step_cost(0, outside), None);
    assert_eq!(
        small.step_cost(8, Cell(4)),
        None,
        "the full 2-D neighbourhood has 8 steps"
    );
    let mut metric = small.metric();
    assert_eq!(metric.cost(&Cell(0), &outside, 0), None);
    assert_eq!(metric.estimate(&Cell(0), &Cell(1), 99), 0.0);
    // Successors of a cell outside the grid do not panic either.
    let mut out = Vec::new();
    small.successors(&Cell(u32::MAX), &mut out);
}

#[test]
fn a_start_with_infinite_heuristic_can_still_be_the_goal() {
    let lattice = unbounded_line();
    let heuristic = FnHeuristic::declared(|_: &u64| f64::INFINITY, Admissibility::Consistent);
    let path = AStar::new(&lattice, CarriedCost, heuristic)
        .search(&5, GoalState(5))
        .unwrap();
    assert_eq!(path.states, [5]);
    assert_eq!(path.cost, 0.0);
    // ... and when it is not, no goal is reachable: nothing is expanded.
    let heuristic = FnHeuristic::declared(|_: &u64| f64::INFINITY, Admissibility::Consistent);
    let result = AStar::new(&lattice, CarriedCost, heuristic).search(&5, GoalState(6));
    let Err(SearchError::NoPath { stats }) = result else {
        panic!("expected NoPath, got {result:?}");
    };
    assert_eq!(stats.expansions, 0);
}
