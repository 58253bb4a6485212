//! LPA\* against a fresh Dijkstra after every round of random edge changes on random directed
//! multigraphs (rises, falls, edges blocked and reopened), and on a grid whose cells along the
//! path are blocked one after another.

use covplan::lattice::{Cell, CornerRule, Grid, GridDistance, Neighbourhood};
use covplan::search::{AStar, Admissibility, Dijkstra, FnHeuristic, GoalState, Lpa, SearchError};
use proptest::prelude::*;

mod common;
use common::graphs::{Adjacency, Weights};

const TOL: f64 = 1e-9;

fn weight() -> impl Strategy<Value = f64> {
    prop_oneof![
        1 => Just(f64::INFINITY),
        2 => (1u8..=10).prop_map(f64::from),
        4 => 0.01..=10.0f64,
    ]
}

/// A graph, its ends, and rounds of changes: (edge number, new weight).
type Case = (
    usize,
    Vec<(usize, usize)>,
    Vec<f64>,
    usize,
    usize,
    Vec<Vec<(usize, f64)>>,
    f64,
);

fn case() -> impl Strategy<Value = Case> {
    (1usize..=25, 1usize..=100).prop_flat_map(|(n, m)| {
        (
            Just(n),
            prop::collection::vec((0..n, 0..n), m),
            prop::collection::vec(weight(), m),
            0..n,
            0..n,
            prop::collection::vec(prop::collection::vec((0..m, weight()), 1..=6), 1..=5),
            0.0..=1.0f64,
        )
    })
}

/// Distances to `goal` by Bellman–Ford on the reversed edges (independent of the searches).
fn distances_to(n: usize, edges: &[(usize, usize)], weights: &[f64], goal: usize) -> Vec<f64> {
    let mut d = vec![f64::INFINITY; n];
    d[goal] = 0.0;
    for _ in 0..n {
        for (&(u, v), &w) in edges.iter().zip(weights) {
            d[u] = d[u].min(w + d[v]);
        }
    }
    d
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn lpa_star_equals_a_fresh_dijkstra_after_every_round_of_changes(
        (n, edges, mut weights, start, goal, rounds, lambda) in case()
    ) {
        let graph = Adjacency::new(n, edges.iter().copied());
        // A heuristic consistent in every round: λ times the distance under the cheapest weight
        // each edge takes in any round.
        let mut lowest = weights.clone();
        for round in &rounds {
            for &(edge, w) in round {
                lowest[edge] = lowest[edge].min(w);
            }
        }
        let floor = distances_to(n, &edges, &lowest, goal);
        for guided in [false, true] {
            let mut weights = weights.clone();
            let heuristic = |v: &usize| if guided { lambda * floor[*v] } else { 0.0 };
            let heuristic = |v: &usize| if floor[*v].is_finite() { heuristic(v) } else { f64::INFINITY };
            let mut lpa = Lpa::new(&graph, start, goal).unwrap();
            for round in 0..=rounds.len() {
                if round > 0 {
                    for &(edge, w) in &rounds[round - 1] {
                        weights[edge] = w;
                        lpa.edges_changed([edges[edge]]);
                    }
                }
                let label = format!("guided {guided}, round {round}");
                let found = lpa.search(
                    &graph,
                    Weights(&weights),
                    FnHeuristic::declared(heuristic, Admissibility::Consistent),
                );
                let fresh = Dijkstra::new(&graph, Weights(&weights)).search(&start, GoalState(goal));
                match (found, fresh) {
                    (Ok(path), Ok(best)) => {
                        prop_assert!((path.cost - best.cost).abs() <= TOL * (1.0 + best.cost), "{label}: {} against {}", path.cost, best.cost);
                        prop_assert_eq!(path.states.first(), Some(&start));
                        prop_assert_eq!(path.states.last(), Some(&goal));
                        let mut sum = 0.0;
                        for pair in path.states.windows(2) {
                            sum += edges.iter().zip(&weights).filter(|(e, _)| **e == (pair[0], pair[1]))
                                .map(|(_, &w)| w).fold(f64::INFINITY, f64::min);
                        }
                        prop_assert!((sum - path.cost).abs() <= TOL * (1.0 + sum), "{label}: path sums to {sum}");
                    }
                    (Err(SearchError::NoPath { .. }), Err(SearchError::NoPath { .. })) => {}
                    (found, fresh) => prop_assert!(false, "{label}: LPA* {found:?}, Dijkstra {fresh:?}"),
                }
            }
        }
        weights.clear();
    }
}

#[test]
fn blocking_cells_on_the_path_is_repaired_with_few_expansions() {
    let mut grid = Grid::new([200, 200], Neighbourhood::Full)
        .unwrap()
        .with_hashed_multipliers(11, 1.0..2.0)
        .unwrap()
        .with_corner_rule(CornerRule::NoCornerCutting);
    let (start, goal) = (grid.cell([5, 5]).unwrap(), grid.cell([190, 170]).unwrap());
    let mut lpa = Lpa::new(&grid, start, goal).unwrap();
    let first = lpa
        .search(&grid, grid.metric(), GridDistance::new(&grid, goal))
        .unwrap();
    let astar = AStar::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
        .search(&start, GoalState(goal))
        .unwrap();
    assert!((first.cost - astar.cost).abs() <= TOL * astar.cost);
    let mut path = first.states;
    // Forward LPA* redoes the states downstream of a change: blocks in the last third of the
    // path (docs/results/variants.md measures the whole range).
    for (round, fraction) in [0.9, 0.8, 0.7, 0.95].into_iter().enumerate() {
        let blocked: Cell = path[((path.len() - 1) as f64 * fraction) as usize];
        lpa.edges_changed(grid.edges_through(blocked));
        grid.set_multiplier(blocked, f64::INFINITY).unwrap();
        let repaired = lpa
            .search(&grid, grid.metric(), GridDistance::new(&grid, goal))
            .unwrap();
        let fresh = AStar::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
            .search(&start, GoalState(goal))
            .unwrap();
        assert!(
            (repaired.cost - fresh.cost).abs() <= TOL * fresh.cost,
            "round {round}"
        );
        assert!(!repaired.states.contains(&blocked));
        assert!(
            repaired.stats.expansions * 2 < fresh.stats.expansions,
            "round {round}: {} repair expansions against {} fresh",
            repaired.stats.expansions,
            fresh.stats.expansions
        );
        path = repaired.states;
    }
}

#[test]
fn lpa_star_refuses_bad_input_and_resumes_after_a_limit() {
    let grid = Grid::new([30, 30], Neighbourhood::Full).unwrap();
    let (start, goal) = (grid.cell([0, 0]).unwrap(), grid.cell([29, 29]).unwrap());
    assert!(matches!(
        Lpa::new(&grid, Cell(900), goal),
        Err(SearchError::StartNotInLattice { .. })
    ));
    assert!(matches!(
        Lpa::new(&grid, start, Cell(900)),
        Err(SearchError::GoalNotInLattice { .. })
    ));
    let mut lpa = Lpa::new(&grid, start, goal).unwrap();
    let admissible = FnHeuristic::declared(|_: &Cell| 0.0, Admissibility::Admissible);
    assert!(matches!(
        lpa.search(&grid, grid.metric(), admissible),
        Err(SearchError::HeuristicNotConsistent { search: "LPA*", .. })
    ));
    let other = Grid::new([31, 30], Neighbourhood::Full).unwrap();
    assert!(matches!(
        lpa.search(&other, other.metric(), GridDistance::new(&other, goal)),
        Err(SearchError::LatticeChanged {
            expected: Some(900),
            found: Some(930)
        })
    ));
    // A limit stops the search; the next one finishes it, and the work adds up to a full one.
    let mut limited = Lpa::new(&grid, start, goal).unwrap().max_expansions(10);
    let stopped = limited.search(&grid, grid.metric(), covplan::search::Zero);
    assert!(matches!(
        stopped,
        Err(SearchError::ExpansionLimit { limit: 10, .. })
    ));
    let mut full = Lpa::new(&grid, start, goal).unwrap();
    let whole = full
        .search(&grid, grid.metric(), covplan::search::Zero)
        .unwrap();
    let mut resumed = None;
    for _ in 0..1000 {
        match limited.search(&grid, grid.metric(), covplan::search::Zero) {
            Ok(path) => {
                resumed = Some(path);
                break;
            }
            Err(SearchError::ExpansionLimit { .. }) => {}
            Err(other) => panic!("{other}"),
        }
    }
    let resumed = resumed.expect("the limited search finishes in pieces");
    assert!((resumed.cost - whole.cost).abs() <= TOL * whole.cost);
    // A zero cost is refused.
    let free = Grid::new([30, 30], Neighbourhood::Full)
        .unwrap()
        .with_multipliers(vec![0.0; 900])
        .unwrap();
    assert!(matches!(
        Lpa::new(&free, start, goal)
            .unwrap()
            .search(&free, free.metric(), covplan::search::Zero),
        Err(SearchError::ZeroCost { search: "LPA*", .. })
    ));
    // A reported edge the lattice does not hold is refused, and kept for the next search.
    lpa.edges_changed([(start, Cell(5000))]);
    assert!(matches!(
        lpa.search(&grid, grid.metric(), GridDistance::new(&grid, goal)),
        Err(SearchError::UnindexedSuccessor { .. })
    ));
}

#[test]
fn an_error_in_the_middle_of_an_expansion_loses_nothing() {
    let edges = [(0, 1), (0, 2), (0, 3), (3, 4)];
    let graph = Adjacency::new(5, edges);
    let mut weights = vec![1.0, f64::NAN, 1.0, 1.0];
    let mut lpa = Lpa::new(&graph, 0, 4).unwrap();
    let zero = || FnHeuristic::declared(|_: &usize| 0.0, Admissibility::Consistent);
    assert!(matches!(
        lpa.search(&graph, Weights(&weights), zero()),
        Err(SearchError::InvalidCost { from: 0, to: 2, .. })
    ));
    weights[1] = 1.0;
    lpa.edges_changed([edges[1]]);
    let path = lpa.search(&graph, Weights(&weights), zero()).unwrap();
    assert_eq!(path.states, [0, 3, 4]);
    assert!((path.cost - 2.0).abs() < 1e-12);
}

#[test]
fn a_cost_too_small_to_lengthen_a_path_is_refused() {
    // S=0, A=1, B=2, G=3: a cycle A ⇄ B of costs that vanish next to 1.
    let edges = [(0, 1), (1, 2), (2, 1), (2, 3), (0, 3)];
    let graph = Adjacency::new(4, edges);
    let weights = [1.0, 1e-17, 1e-17, 1.0, 5.0];
    let mut lpa = Lpa::new(&graph, 0, 3).unwrap();
    let zero = FnHeuristic::declared(|_: &usize| 0.0, Admissibility::Consistent);
    let refused = lpa.search(&graph, Weights(&weights), zero).unwrap_err();
    assert!(
        matches!(refused, SearchError::ZeroCost { cost, .. } if (cost - 1e-17).abs() < 1e-30),
        "{refused}"
    );
    assert!(refused.to_string().contains("lengthen"), "{refused}");
}
