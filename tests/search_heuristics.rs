//! Heuristics and weights: NaN and negative values, infinite values that prune (also at the
//! start), invalid weights, re-opening under an admissible but inconsistent heuristic, and
//! improvements below the resolution of `f`.
//!
//! Every expected value here is either derived by hand (the comment next to it says how) or
//! computed by an independent route.

#![allow(
    clippy::float_cmp,
    reason = "costs compared exactly are sums of exactly representable values, derived by hand"
)]

mod common;

use covplan::search::{
    AStar, Admissibility, CarriedCost, FnHeuristic, GoalState, Lattice, SearchError, Zero, astar_fn,
};

use common::search::{QUEUES, edge_list, unbounded_line};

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

// ---------------------------------------------------------------------------------------------
// An infinite heuristic at the start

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
