//! Limits (`max_expansions`, `time_limit`, zero limits), lattices that break their promises, and
//! error messages that say what to fix.
//!
//! Every expected value here is either derived by hand (the comment next to it says how) or
//! computed by an independent route.

#![allow(
    clippy::float_cmp,
    reason = "costs compared exactly are sums of exactly representable values, derived by hand"
)]

mod common;

use std::time::Duration;

use covplan::lattice::GridError;
use covplan::search::{
    AStar, CarriedCost, Dijkstra, GoalState, Lattice, LimitKind, Limits, Metric, QueueKind,
    SearchError, Stats, Zero, dijkstra_fn,
};

use common::search::{QUEUES, unbounded_line};

#[allow(
    clippy::trivially_copy_pass_by_ref,
    reason = "a goal predicate takes its state by reference"
)]
fn never(_: &u64) -> bool {
    false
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
// Faulty lattices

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
