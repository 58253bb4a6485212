//! Why a search returned no path.

use std::fmt::Debug;
use std::time::Duration;

use super::Stats;

/// Which of the [`Limits`](super::Limits) an error is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum LimitKind {
    /// [`Limits::max_expansions`](super::Limits::max_expansions).
    MaxExpansions,
    /// [`Limits::time_limit`](super::Limits::time_limit).
    TimeLimit,
}

impl std::fmt::Display for LimitKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::MaxExpansions => "max_expansions",
            Self::TimeLimit => "time_limit",
        })
    }
}

/// Why a search returned no path.
///
/// The variants for a search that ran ([`NoPath`](SearchError::NoPath), the two limits, invalid
/// values met on the way) carry the [`Stats`] of the work done; [`stats`](SearchError::stats)
/// returns them.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SearchError<S> {
    /// Every state reachable from the start was expanded and none is a goal.
    #[error("no path: no goal is reachable from the start ({} states expanded)", stats.expansions)]
    NoPath {
        /// The work done.
        stats: Stats,
    },
    /// The search would have expanded more than `max_expansions` states.
    #[error(
        "expansion limit reached: {limit} states expanded without reaching a goal; raise \
         `max_expansions` or use a better-informed heuristic"
    )]
    ExpansionLimit {
        /// The limit that was set.
        limit: u64,
        /// The work done.
        stats: Stats,
    },
    /// The search ran for longer than `time_limit`.
    #[error(
        "time limit of {limit:?} reached after {} expansions without reaching a goal; raise \
         `time_limit` or use a better-informed heuristic",
        stats.expansions
    )]
    TimeLimit {
        /// The limit that was set.
        limit: Duration,
        /// The work done.
        stats: Stats,
    },
    /// The metric returned a NaN or negative cost.
    #[error(
        "invalid edge cost {cost} for {from:?} -> {to:?}: a metric must return a finite, \
         non-negative cost, or `None` for an edge that cannot be traversed"
    )]
    InvalidCost {
        /// The edge's source.
        from: S,
        /// The edge's target.
        to: S,
        /// The value returned.
        cost: f64,
        /// The work done.
        stats: Stats,
    },
    /// The cost of a path, a sum of finite edge costs, exceeds the largest `f64`: the metric's
    /// costs are too large to add up (scale them down).
    #[error(
        "the cost of the path to {to:?} through {from:?} overflows to infinity: edge costs \
         this large cannot be summed in f64; scale the metric's costs down"
    )]
    CostOverflow {
        /// The last state of the path whose cost is finite.
        from: S,
        /// The state whose path cost overflows.
        to: S,
        /// The work done.
        stats: Stats,
    },
    /// The metric returned a cost below the [`min_cost`](super::Metric::min_cost) it declares.
    #[error(
        "edge cost {cost} for {from:?} -> {to:?} is below the metric's declared `min_cost` \
         {min_cost}: lower `min_cost` to at most the cheapest edge (0 always holds)"
    )]
    CostBelowMinimum {
        /// The edge's source.
        from: S,
        /// The edge's target.
        to: S,
        /// The value returned.
        cost: f64,
        /// The minimum the metric declares.
        min_cost: f64,
        /// The work done.
        stats: Stats,
    },
    /// The metric declares a [`min_cost`](super::Metric::min_cost) that is NaN, negative or
    /// infinite.
    #[error(
        "metric declares min_cost {min_cost}: it must be finite and non-negative (0 if unknown)"
    )]
    InvalidMinimumCost {
        /// The value declared.
        min_cost: f64,
    },
    /// The metric returned a NaN or negative estimate (or, to LazySP or LRA\*, negative infinity).
    #[error(
        "invalid edge estimate {estimate} for {from:?} -> {to:?}: a metric's estimate must be \
         non-negative and at most the edge's cost (infinite for an edge known to be blocked)"
    )]
    InvalidEstimate {
        /// The edge's source.
        from: S,
        /// The edge's target.
        to: S,
        /// The value returned.
        estimate: f64,
        /// The work done.
        stats: Stats,
    },
    /// The heuristic returned a NaN or negative value.
    #[error(
        "invalid heuristic value {value} at {state:?}: a heuristic must return a non-negative \
         value, or infinity for a state from which no goal can be reached"
    )]
    InvalidHeuristic {
        /// The state it was asked about.
        state: S,
        /// The value returned.
        value: f64,
        /// The work done.
        stats: Stats,
    },
    /// The start is not a state of the lattice ([`Lattice::contains`](super::Lattice::contains)).
    #[error("start {start:?} is not a state of the lattice")]
    StartNotInLattice {
        /// The start given.
        start: S,
    },
    /// The lattice has a dense index but produced a successor outside it (a bug in the
    /// lattice), or a search without one reached more than 2^32 − 2 states.
    #[error(
        "lattice produced successor {to:?} of {from:?} that has no dense index: a lattice with \
         `index_count` must index every state it produces (without one, a search can hold at \
         most 2^32 - 2 states)"
    )]
    UnindexedSuccessor {
        /// The state being expanded.
        from: S,
        /// The successor without an index.
        to: S,
    },
    /// A state's successors differed in number or order between two of its expansions (a bug
    /// in the lattice): [`LraStar`](super::LraStar) identifies an edge by its position among
    /// them. (A changed edge value or estimate at the same position is not detected.)
    #[error(
        "the successors of {state:?} changed between two expansions: LRA* needs a lattice that \
         lists a state's successors in the same order every time"
    )]
    SuccessorsChanged {
        /// The state expanded again.
        state: S,
    },
    /// The lattice's `state_at` returned `None` for an index its `index_of` produced: a bug in
    /// the lattice.
    #[error(
        "lattice has no state at dense index {index}, which its `index_of` produced: `state_at` \
         must invert `index_of`"
    )]
    UnindexedState {
        /// The index.
        index: usize,
    },
    /// The lattice's dense index is larger than the `u32` slots the algorithms use.
    #[error("lattice has {count} dense indices; at most 2^32 - 2 are supported")]
    LatticeTooLarge {
        /// The lattice's `index_count`.
        count: usize,
    },
    /// A limit was set to zero.
    #[error("`{limit}` is zero, so no search could run; leave it `None` for no limit")]
    InvalidLimit {
        /// Which limit.
        limit: LimitKind,
    },
    /// [`QueueKind::Radix`](super::QueueKind::Radix) was asked for a search whose queue keys
    /// can decrease: A\* with a weight above 1, or with a heuristic not declared consistent.
    #[error(
        "the radix queue needs keys that never decrease, which A* guarantees only with weight 1 \
         and a consistent heuristic; use `QueueKind::Auto` or `QueueKind::BinaryHeap`"
    )]
    QueueNeedsMonotoneKeys,
    /// [`QueueKind::Buckets`](super::QueueKind::Buckets) was asked for a search other than
    /// Dijkstra, or for Dijkstra on a metric without a positive
    /// [`min_cost`](super::Metric::min_cost) or with route-dependent costs.
    #[error(
        "the bucket queue is for Dijkstra on a metric with a positive `min_cost` and costs that \
         do not depend on the route; use `QueueKind::Auto` or `QueueKind::Radix`"
    )]
    QueueNeedsMinimumCost,
    /// Lazy search needs edge costs that do not depend on the route to an edge.
    #[error(
        "LRA* needs a metric whose costs do not depend on the route (edges evaluated once and \
         cached); this metric's do: use a route-independent metric, or A*"
    )]
    RouteDependentMetric,
    /// The LRA\* lookahead is zero.
    #[error(
        "LRA* lookahead is 0: it must be at least 1 (1 = LWA*), or `INFINITE_LOOKAHEAD` (LazySP)"
    )]
    InvalidLookahead,
    /// The A\* weight is not a finite number ≥ 1.
    #[error("A* weight {weight} is invalid: it must be finite and at least 1 (1 = plain A*)")]
    InvalidWeight {
        /// The weight given.
        weight: f64,
    },
    /// A search that needs [consistent](super::Admissibility::Consistent) heuristics
    /// (bidirectional A\*, incremental replanning) was given one that is not declared so.
    #[error(
        "{search} needs a consistent heuristic, and the {which} one is declared {declared:?}: \
         declare a consistent one, or use the zero heuristic (Dijkstra's order)"
    )]
    HeuristicNotConsistent {
        /// The search.
        search: &'static str,
        /// Which of its heuristics: "forward" (to the goal) or "backward" (to the start).
        which: &'static str,
        /// What the heuristic declared.
        declared: super::Admissibility,
    },
    /// A search that needs every edge to lengthen a path met one that does not: a zero cost, or
    /// one too small to change the path's cost in floating point. LPA\*, whose repair a cycle of
    /// such edges could keep at a cost that has risen.
    #[error(
        "{search} needs edge costs that lengthen every path, and the edge {from:?} -> {to:?} \
         costs {cost}, which leaves the path's cost unchanged: give it a larger cost, or search \
         afresh with A*"
    )]
    ZeroCost {
        /// The search.
        search: &'static str,
        /// The edge's first state.
        from: S,
        /// The edge's second state.
        to: S,
        /// Its cost.
        cost: f64,
        /// The work done.
        stats: Stats,
    },
    /// A search that runs back from the goal (or, for LPA\*, keeps the edges into each state)
    /// was asked for where the lattice does not list predecessors, the goal is a set of states,
    /// or no heuristic to the start is known.
    #[error(
        "{search} needs one goal state on a lattice that lists predecessors (`Predecessors`) \
         and, for NBA*, a heuristic to the start: run it on grids, MovingAI maps or the SE(2) \
         task lattice to one goal cell, or call `search::Bidirectional` or `search::Lpa` on \
         such a lattice"
    )]
    NeedsPredecessors {
        /// The search.
        search: &'static str,
    },
    /// The goal state is not in the lattice (a search that starts from the goal too).
    #[error("goal {goal:?} is not in the lattice")]
    GoalNotInLattice {
        /// The goal given.
        goal: S,
    },
    /// An incremental search was resumed on a lattice whose dense index differs from the one it
    /// was built on.
    #[error(
        "the lattice has {found:?} indexed states, but this incremental search was built on one \
         with {expected:?}: start a new search on the new lattice"
    )]
    LatticeChanged {
        /// The index count the search was built on.
        expected: Option<usize>,
        /// The index count of the lattice given now.
        found: Option<usize>,
    },
    /// ARA\*'s weight step is not a finite number > 0.
    #[error("weight step {step} is invalid: ARA* lowers its weight by a finite step > 0")]
    InvalidWeightStep {
        /// The step given.
        step: f64,
    },
}

impl<S> SearchError<S> {
    /// The same error with its states mapped by `f`: for a lattice whose states wrap another's
    /// (a cell and more), to report in the inner lattice's terms. Dense indices and counts
    /// (`UnindexedState`, `LatticeTooLarge`) stay the outer lattice's.
    pub fn map_states<T>(self, f: impl Fn(S) -> T) -> SearchError<T> {
        use SearchError as E;
        match self {
            Self::NoPath { stats } => E::NoPath { stats },
            Self::ExpansionLimit { limit, stats } => E::ExpansionLimit { limit, stats },
            Self::TimeLimit { limit, stats } => E::TimeLimit { limit, stats },
            Self::InvalidCost {
                from,
                to,
                cost,
                stats,
            } => E::InvalidCost {
                from: f(from),
                to: f(to),
                cost,
                stats,
            },
            Self::CostOverflow { from, to, stats } => E::CostOverflow {
                from: f(from),
                to: f(to),
                stats,
            },
            Self::CostBelowMinimum {
                from,
                to,
                cost,
                min_cost,
                stats,
            } => E::CostBelowMinimum {
                from: f(from),
                to: f(to),
                cost,
                min_cost,
                stats,
            },
            Self::InvalidMinimumCost { min_cost } => E::InvalidMinimumCost { min_cost },
            Self::InvalidEstimate {
                from,
                to,
                estimate,
                stats,
            } => E::InvalidEstimate {
                from: f(from),
                to: f(to),
                estimate,
                stats,
            },
            Self::InvalidHeuristic {
                state,
                value,
                stats,
            } => E::InvalidHeuristic {
                state: f(state),
                value,
                stats,
            },
            Self::StartNotInLattice { start } => E::StartNotInLattice { start: f(start) },
            Self::UnindexedSuccessor { from, to } => E::UnindexedSuccessor {
                from: f(from),
                to: f(to),
            },
            Self::SuccessorsChanged { state } => E::SuccessorsChanged { state: f(state) },
            Self::UnindexedState { index } => E::UnindexedState { index },
            Self::LatticeTooLarge { count } => E::LatticeTooLarge { count },
            Self::InvalidLimit { limit } => E::InvalidLimit { limit },
            Self::QueueNeedsMonotoneKeys => E::QueueNeedsMonotoneKeys,
            Self::QueueNeedsMinimumCost => E::QueueNeedsMinimumCost,
            Self::RouteDependentMetric => E::RouteDependentMetric,
            Self::InvalidLookahead => E::InvalidLookahead,
            Self::InvalidWeight { weight } => E::InvalidWeight { weight },
            Self::InvalidWeightStep { step } => E::InvalidWeightStep { step },
            Self::HeuristicNotConsistent {
                search,
                which,
                declared,
            } => E::HeuristicNotConsistent {
                search,
                which,
                declared,
            },
            Self::ZeroCost {
                search,
                from,
                to,
                cost,
                stats,
            } => E::ZeroCost {
                search,
                from: f(from),
                to: f(to),
                cost,
                stats,
            },
            Self::NeedsPredecessors { search } => E::NeedsPredecessors { search },
            Self::GoalNotInLattice { goal } => E::GoalNotInLattice { goal: f(goal) },
            Self::LatticeChanged { expected, found } => E::LatticeChanged { expected, found },
        }
    }

    /// The statistics of the search, if it ran before it failed.
    #[must_use]
    pub fn stats(&self) -> Option<&Stats> {
        match self {
            Self::NoPath { stats }
            | Self::ExpansionLimit { stats, .. }
            | Self::TimeLimit { stats, .. }
            | Self::InvalidCost { stats, .. }
            | Self::CostOverflow { stats, .. }
            | Self::CostBelowMinimum { stats, .. }
            | Self::InvalidEstimate { stats, .. }
            | Self::InvalidHeuristic { stats, .. }
            | Self::ZeroCost { stats, .. } => Some(stats),
            _ => None,
        }
    }

    /// The statistics, mutable (see [`stats`](Self::stats)).
    pub(crate) fn stats_mut(&mut self) -> Option<&mut Stats> {
        match self {
            Self::NoPath { stats }
            | Self::ExpansionLimit { stats, .. }
            | Self::TimeLimit { stats, .. }
            | Self::InvalidCost { stats, .. }
            | Self::CostOverflow { stats, .. }
            | Self::CostBelowMinimum { stats, .. }
            | Self::InvalidEstimate { stats, .. }
            | Self::InvalidHeuristic { stats, .. }
            | Self::ZeroCost { stats, .. } => Some(stats),
            _ => None,
        }
    }
}
