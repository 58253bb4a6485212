//! petgraph graphs as lattices, and the end cases of a search on them and on grids and closures
//! alike: no path, start equal to goal, a start outside the lattice; undirected graphs, stable
//! graphs with removed nodes, integer edge weights.
//!
//! Every expected value here is either derived by hand (the comment next to it says how) or
//! computed by an independent route.

#![cfg(feature = "petgraph")]
#![allow(
    clippy::float_cmp,
    reason = "costs compared exactly are sums of exactly representable values, derived by hand"
)]

mod common;

use std::collections::BTreeSet;

use covplan::lattice::{Cell, EdgeWeights, GraphLattice, Grid, GridDistance, Neighbourhood};
use covplan::petgraph::graph::{DiGraph, NodeIndex, UnGraph};
use covplan::petgraph::stable_graph::StableDiGraph;
use covplan::search::{
    AStar, CarriedCost, Dijkstra, FnLattice, GoalState, Lattice, QueueKind, SearchError, Zero,
    dijkstra_fn,
};

use common::search::{QUEUES, unbounded_line};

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
