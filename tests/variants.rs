//! The bounded A\* variants against an independent brute force (Floyd–Warshall) on random
//! directed multigraphs, with every queue and four heuristics: zero, consistent `λ·d*`,
//! admissible but inconsistent `u_v·d*`, and inadmissible `k·d*` (`k` up to 3).
//!
//! - ARA\*: every improvement keeps its bound, costs fall and bounds do not rise, each path is a
//!   real path costing the sum of its edges, and a complete search ends at the optimum. Then its
//!   limits and bad input.
//! - Focal search: within its weight of the optimum for every admissible heuristic, whatever the
//!   secondary estimate.

use covplan::lattice::{Grid, GridDistance, Neighbourhood};
use covplan::search::{
    Admissibility, AnytimePath, Ara, Dijkstra, FnHeuristic, FnLattice, Focal, GoalState, QueueKind,
    SearchError,
};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

mod common;
use common::graphs::floyd_warshall;

const TOL: f64 = 1e-9;

#[derive(Clone, Debug)]
struct Case {
    n: usize,
    edges: Vec<(usize, usize, f64)>,
    start: usize,
    goal: usize,
    /// Per-state factors of the heuristic, in [0, 1] (times 3 for the inadmissible one).
    factors: Vec<f64>,
    lambda: f64,
    initial: f64,
    step: f64,
}

fn weight() -> impl Strategy<Value = f64> {
    prop_oneof![
        2 => Just(0.0),
        2 => (0u8..=10).prop_map(f64::from),
        4 => 0.0..=10.0f64,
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
                prop::collection::vec(0.0..=1.0f64, n),
                0.0..=1.0f64,
                prop_oneof![1 => Just(1.0), 4 => 1.0..=5.0f64],
                prop_oneof![Just(0.3), Just(0.5), Just(1.0), Just(10.0)],
            )
        })
        .prop_map(
            |(n, edges, start, goal, factors, lambda, initial, step)| Case {
                n,
                edges,
                start,
                goal,
                factors,
                lambda,
                initial,
                step,
            },
        )
}

/// A heuristic with its name and what it promises.
type Named<'a> = (&'a str, Box<dyn Fn(&usize) -> f64 + 'a>, Admissibility);

/// Checks one anytime result against the optimum `best`.
fn check(
    label: &str,
    case: &Case,
    found: &AnytimePath<usize>,
    best: f64,
    admissible: bool,
) -> Result<(), TestCaseError> {
    let path = &found.path;
    prop_assert_eq!(path.states.first(), Some(&case.start), "{}", label);
    prop_assert_eq!(path.states.last(), Some(&case.goal), "{}", label);
    // A real path, whose cost is the sum of some of its edges: at least the cheapest ones.
    let mut cheapest = 0.0;
    for pair in path.states.windows(2) {
        let edge = case
            .edges
            .iter()
            .filter(|&&(u, v, _)| u == pair[0] && v == pair[1])
            .map(|&(_, _, w)| w)
            .fold(f64::INFINITY, f64::min);
        prop_assert!(edge.is_finite(), "{label}: no edge {pair:?}");
        cheapest += edge;
    }
    prop_assert!(
        path.cost >= cheapest - TOL,
        "{label}: {} < {cheapest}",
        path.cost
    );
    prop_assert!(path.cost >= best - TOL, "{label}: below the optimum {best}");
    prop_assert!(!found.solutions.is_empty(), "{}", label);
    let last = found.solutions.last().unwrap();
    prop_assert!(
        (last.cost - path.cost).abs() <= TOL,
        "{label}: last solution"
    );
    for pair in found.solutions.windows(2) {
        prop_assert!(pair[1].cost <= pair[0].cost + TOL, "{label}: cost rose");
        prop_assert!(pair[1].bound <= pair[0].bound, "{label}: bound rose");
        prop_assert!(
            pair[1].elapsed >= pair[0].elapsed,
            "{label}: time went back"
        );
        prop_assert!(pair[1].weight <= pair[0].weight, "{label}: weight rose");
    }
    if admissible {
        for solution in &found.solutions {
            prop_assert!(solution.bound >= 1.0, "{label}: bound below 1");
            prop_assert!(
                solution.cost <= solution.bound * best + TOL * (1.0 + best),
                "{label}: cost {} above bound {} × optimum {best}",
                solution.cost,
                solution.bound
            );
        }
        prop_assert!(found.complete, "{label}: an unlimited search completes");
    } else {
        prop_assert!(found.solutions.iter().all(|i| i.bound == f64::INFINITY));
    }
    if found.complete {
        prop_assert!(
            (path.cost - best).abs() <= TOL * (1.0 + best),
            "{label}: not optimal"
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn ara_keeps_its_bounds_and_ends_optimal(case in case()) {
        let dist = floyd_warshall(case.n, &case.edges);
        let to_goal: Vec<f64> = (0..case.n).map(|v| dist[v][case.goal]).collect();
        let best = dist[case.start][case.goal];
        let mut adjacency = vec![Vec::new(); case.n];
        for &(u, v, w) in &case.edges {
            adjacency[u].push((v, w));
        }
        let lattice = FnLattice::new(|&v: &usize| adjacency[v].iter().copied());
        let scaled = |factor: f64, v: usize| {
            if to_goal[v].is_finite() { factor * to_goal[v] } else { f64::INFINITY }
        };
        let heuristics: [Named<'_>; 4] = [
            ("zero", Box::new(|_| 0.0), Admissibility::Consistent),
            ("consistent", Box::new(|&v| scaled(case.lambda, v)), Admissibility::Consistent),
            ("admissible", Box::new(|&v| scaled(case.factors[v], v)), Admissibility::Admissible),
            ("inadmissible", Box::new(|&v| scaled(3.0 * case.factors[v], v)), Admissibility::Inadmissible),
        ];
        for (name, h, admissibility) in &heuristics {
            for queue in [QueueKind::BinaryHeap, QueueKind::DecreaseKey, QueueKind::default()] {
                let label = format!("{name} {queue:?} ε₀ {} step {}", case.initial, case.step);
                let result = Ara::new(
                    &lattice,
                    covplan::search::CarriedCost,
                    FnHeuristic::declared(|v: &usize| h(v), *admissibility),
                )
                .initial_weight(case.initial)
                .weight_step(case.step)
                .queue(queue)
                .search(&case.start, GoalState(case.goal));
                match result {
                    Ok(found) => {
                        prop_assert!(best.is_finite(), "{label}: found a path where none is");
                        check(&label, &case, &found, best, admissibility.is_admissible())?;
                        if admissibility.is_consistent() {
                            // The first iteration is a weighted A* at ε₀.
                            let first = found.solutions[0];
                            prop_assert!(first.cost <= case.initial * best + TOL * (1.0 + best));
                        }
                    }
                    Err(SearchError::NoPath { .. }) => {
                        prop_assert!(best.is_infinite(), "{label}: missed the optimum {best}");
                    }
                    Err(error) => prop_assert!(false, "{label}: {error:?}"),
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn focal_search_stays_within_its_weight(case in case(), seed in 0u64..1000) {
        let dist = floyd_warshall(case.n, &case.edges);
        let to_goal: Vec<f64> = (0..case.n).map(|v| dist[v][case.goal]).collect();
        let best = dist[case.start][case.goal];
        let mut adjacency = vec![Vec::new(); case.n];
        for &(u, v, w) in &case.edges {
            adjacency[u].push((v, w));
        }
        let lattice = FnLattice::new(|&v: &usize| adjacency[v].iter().copied());
        let scaled = |factor: f64, v: usize| {
            if to_goal[v].is_finite() { factor * to_goal[v] } else { f64::INFINITY }
        };
        // Any secondary estimate, even one unrelated to the costs.
        let noise = |v: &usize| ((*v as u64 + 1) * (seed + 7) % 13) as f64;
        let weight = case.initial;
        for (name, admissible) in [("consistent", true), ("admissible", true), ("inadmissible", false)] {
            let h = |v: &usize| match name {
                "consistent" => scaled(case.lambda, *v),
                "admissible" => scaled(case.factors[*v], *v),
                _ => scaled(3.0 * case.factors[*v], *v),
            };
            for secondary in [false, true] {
                let label = format!("{name} secondary {secondary} w {weight}");
                let search = Focal::new(&lattice, covplan::search::CarriedCost, FnHeuristic::new(h))
                    .weight(weight);
                let result = if secondary {
                    search.secondary(FnHeuristic::new(noise)).search(&case.start, GoalState(case.goal))
                } else {
                    let mut search = search;
                    search.search(&case.start, GoalState(case.goal))
                };
                match result {
                    Ok(path) => {
                        prop_assert!(best.is_finite(), "{label}: a path where none is");
                        prop_assert_eq!(path.states.first(), Some(&case.start));
                        prop_assert_eq!(path.states.last(), Some(&case.goal));
                        prop_assert!(path.cost >= best - TOL, "{label}: below the optimum");
                        if admissible {
                            prop_assert!(
                                path.cost <= weight * best + TOL * (1.0 + best),
                                "{label}: {} above {weight} × {best}", path.cost
                            );
                        }
                    }
                    Err(SearchError::NoPath { .. }) => {
                        prop_assert!(best.is_infinite(), "{label}: missed the optimum {best}");
                    }
                    Err(error) => prop_assert!(false, "{label}: {error:?}"),
                }
            }
        }
    }
}

#[test]
fn focal_search_at_weight_one_is_optimal_and_refuses_bad_weights() {
    let (grid, start, goal) = walled_grid();
    let optimum = Dijkstra::new(&grid, grid.metric())
        .search(&start, GoalState(goal))
        .unwrap()
        .cost;
    let exact = Focal::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
        .weight(1.0)
        .search(&start, GoalState(goal))
        .unwrap();
    assert!((exact.cost - optimum).abs() < 1e-9);
    let loose = Focal::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
        .weight(2.0)
        .search(&start, GoalState(goal))
        .unwrap();
    assert!(loose.cost <= 2.0 * optimum + 1e-9);
    // Where the heuristic is far below the costs, the focal list lets the search run ahead.
    let costly = Grid::new([200, 200], Neighbourhood::Full)
        .unwrap()
        .with_hashed_multipliers(5, 1.0..2.0)
        .unwrap();
    let (from, to) = (
        costly.cell([0, 0]).unwrap(),
        costly.cell([199, 199]).unwrap(),
    );
    let search = |weight| {
        Focal::new(&costly, costly.metric(), GridDistance::new(&costly, to))
            .weight(weight)
            .search(&from, GoalState(to))
            .unwrap()
    };
    let (exact, loose) = (search(1.0), search(1.5));
    assert!(loose.cost <= 1.5 * exact.cost + 1e-9);
    assert!(loose.stats.expansions * 10 < exact.stats.expansions);
    for weight in [0.5, f64::NAN, f64::INFINITY] {
        let error = Focal::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
            .weight(weight)
            .search(&start, GoalState(goal))
            .unwrap_err();
        assert!(
            matches!(error, SearchError::InvalidWeight { .. }),
            "{error:?}"
        );
    }
}

/// A 200 × 200 grid with a long wall: ARA\*'s first path comes at once, and the last is the
/// optimum Dijkstra finds, after several solutions.
fn walled_grid() -> (Grid<2>, covplan::lattice::Cell, covplan::lattice::Cell) {
    let open = Grid::new([200, 200], Neighbourhood::Full).unwrap();
    let mut map = vec![true; open.len()];
    for y in 20..200 {
        map[open.cell([100, y]).unwrap().0 as usize] = false;
    }
    let grid = Grid::from_bitmap([200, 200], Neighbourhood::Full, &map).unwrap();
    let start = grid.cell([10, 190]).unwrap();
    let goal = grid.cell([190, 190]).unwrap();
    (grid, start, goal)
}

#[test]
fn ara_improves_on_a_grid_and_ends_at_the_optimum() {
    let (grid, start, goal) = walled_grid();
    let optimum = Dijkstra::new(&grid, grid.metric())
        .search(&start, GoalState(goal))
        .unwrap()
        .cost;
    let found = Ara::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
        .initial_weight(3.0)
        .weight_step(0.5)
        .search(&start, GoalState(goal))
        .unwrap();
    assert!(found.complete);
    assert!((found.path.cost - optimum).abs() < 1e-9);
    assert!(
        found.bound() <= 1.0,
        "a bound is at least 1: this one is exactly 1"
    );
    assert!(found.solutions.len() >= 2, "{:?}", found.solutions);
    let first = found.solutions[0];
    assert!((first.weight - 3.0).abs() < 1e-12 && first.cost <= 3.0 * optimum);
    // The expansions are counted over all iterations.
    let last = found.solutions.last().unwrap();
    assert!(last.expansions <= found.path.stats.expansions);
    assert!(first.expansions < last.expansions);
}

#[test]
fn ara_stopped_by_a_limit_returns_its_best_path_with_a_bound() {
    let (grid, start, goal) = walled_grid();
    let full = Ara::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
        .search(&start, GoalState(goal))
        .unwrap();
    let first = full.solutions[0].expansions;
    // Enough for the first path, not for the proof.
    let limited = Ara::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
        .max_expansions(first + 1)
        .search(&start, GoalState(goal))
        .unwrap();
    assert!(!limited.complete);
    assert!(limited.bound() >= 1.0 && limited.bound() <= 3.0);
    assert!(limited.path.cost >= full.path.cost - 1e-9);
    assert!(limited.path.cost <= limited.bound() * full.path.cost + 1e-9);
    assert!(limited.path.stats.expansions <= first + 1);
    // Before the first path, a limit is an error.
    let error = Ara::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
        .max_expansions(5)
        .search(&start, GoalState(goal))
        .unwrap_err();
    assert!(matches!(
        error,
        SearchError::ExpansionLimit { limit: 5, .. }
    ));
}

#[test]
fn ara_refuses_bad_weights() {
    let (grid, start, goal) = walled_grid();
    for weight in [0.5, f64::NAN, f64::INFINITY] {
        let error = Ara::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
            .initial_weight(weight)
            .search(&start, GoalState(goal))
            .unwrap_err();
        assert!(
            matches!(error, SearchError::InvalidWeight { .. }),
            "{error:?}"
        );
    }
    for step in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let error = Ara::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
            .weight_step(step)
            .search(&start, GoalState(goal))
            .unwrap_err();
        assert!(error.to_string().contains("weight step"), "{error}");
    }
}

#[test]
fn ara_at_weight_one_is_astar() {
    let (grid, start, goal) = walled_grid();
    let astar = covplan::search::AStar::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
        .search(&start, GoalState(goal))
        .unwrap();
    let found = Ara::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
        .initial_weight(1.0)
        .search(&start, GoalState(goal))
        .unwrap();
    assert_eq!(found.solutions.len(), 1);
    assert!((found.path.cost - astar.cost).abs() < 1e-9);
    assert_eq!(found.path.stats.expansions, astar.stats.expansions);
}
