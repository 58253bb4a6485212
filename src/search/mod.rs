//! The generic search framework: the traits, the result types and the algorithms.
//!
//! A search problem is a [`Lattice`] (an implicit graph: the successors of a state), a
//! [`Metric`] (what an edge costs, possibly expensive to find out), a [`Heuristic`] (an estimate
//! of the cost to go) and a [`Goal`] (a state, or any predicate); its nodes are [`State`]s.
//! Nothing here knows what the states stand for: grids, graphs and any implicit graph of your
//! own are all just lattices.
//!
//! | algorithm | file | needs |
//! | --- | --- | --- |
//! | [`Dijkstra`] | `dijkstra.rs` | lattice, metric |
//! | [`AStar`] (weighted with ε ≥ 1) | `astar.rs` | lattice, metric, heuristic |
//! | [`Ara`] (ARA\*, anytime: ε falls to 1, each path with a proven bound) | `ara.rs` | lattice, metric, heuristic |
//! | [`Focal`] (focal search, A\*ε: within `w` of the optimum, chosen by a second estimate) | `focal.rs` | lattice, metric, heuristic (and any secondary estimate) |
//! | [`Bidirectional`] (Dijkstra from both ends, or NBA\*: A\* from both ends) | `bidirectional.rs` | lattice with [`Predecessors`], metric, two consistent heuristics |
//! | [`Lpa`] (Lifelong Planning A\*: the path repaired after edge costs change) | `lpa.rs` | lattice with [`Predecessors`], metric, consistent heuristic |
//! | [`LraStar`] (lookahead α: LWA\* at 1, LazySP at ∞) | `lra.rs` | lattice, metric with estimates, heuristic |
//! | [`LazySp`] (LazySP with the Forward, Reverse, Alternate or Expand [`Selector`]) | `lazysp.rs` | lattice, metric with estimates, heuristic |
//! | [`dijkstra_fn`], [`astar_fn`], [`astar_fn_consistent`] | `closures.rs` | plain closures, as in the `pathfinding` crate |
//!
//! Every algorithm returns [`Path`] (states, cost, [`Stats`]) or a [`SearchError`] which, when the
//! search ran, still carries its statistics.
//!
//! # Storage
//!
//! A lattice that reports a dense index ([`Lattice::index_count`]) gets its per-state records
//! kept by that index: in one `Vec` for the whole lattice (up to 2^22 states), or in pages of 8
//! states allocated as the search reaches them (beyond that, and in a [`SearchSpace`] that many
//! queries share, so that each costs what it touches). Any other lattice gets a fast (Fx) hash
//! map. An index spares a hash lookup per edge, so index your lattice if you can.

mod ara;
mod astar;
mod bidirectional;
mod cache;
mod closures;
mod dijkstra;
mod error;
mod focal;
mod lazysp;
mod lpa;
mod lra;
mod predecessors;
mod queue;
mod run;
mod space;
mod store;

use std::fmt::Debug;
use std::hash::Hash;
use std::time::Duration;

pub use ara::{AnytimePath, Ara, BoundedSolution};
pub use astar::AStar;
pub use bidirectional::Bidirectional;
pub use cache::EdgeCache;
pub use closures::{CarriedCost, FnLattice, astar_fn, astar_fn_consistent, dijkstra_fn};
pub use dijkstra::Dijkstra;
pub use error::{LimitKind, SearchError};
pub use focal::Focal;
pub use lazysp::{LazySp, Selector};
pub use lpa::Lpa;
pub use lra::{INFINITE_LOOKAHEAD, LraStar};
pub use predecessors::{PredecessorMismatch, Predecessors, check_predecessors};
pub use queue::QueueKind;
pub use space::SearchSpace;

/// A node of a lattice.
///
/// Every `Clone + Eq + Hash + Debug` type is a state; there is nothing to implement.
pub trait State: Clone + Eq + Hash + Debug {}

impl<T: Clone + Eq + Hash + Debug> State for T {}

/// An implicit graph: the successors of a state, and optionally a dense index of its states.
///
/// Each successor comes with an [`Edge`](Lattice::Edge) value, which tells the [`Metric`] which
/// edge it is pricing: a direction number on a grid, an edge reference in a `petgraph` graph, the
/// cost itself for [closure lattices](FnLattice). Lattices do not price edges; metrics do, so that
/// an expensive cost can be deferred or cached.
///
/// # Dense index
///
/// A lattice with finitely many states should say so with [`index_count`](Lattice::index_count)
/// and give a bijection between its states and `0..index_count` with
/// [`index_of`](Lattice::index_of) and [`state_at`](Lattice::state_at). Algorithms then keep their
/// records in vectors instead of hash maps.
pub trait Lattice {
    /// The nodes of the lattice.
    type State: State;
    /// What a metric needs to know about an edge beyond its two end states.
    type Edge: Copy;

    /// Appends the successors of `state`, each with its edge, to `out`.
    ///
    /// The caller owns and clears `out`, so a search allocates it once, not once per expansion.
    fn successors(&self, state: &Self::State, out: &mut Vec<(Self::State, Self::Edge)>);

    /// Whether `state` belongs to the lattice. Algorithms reject a start for which this is false.
    ///
    /// The default answers from the dense index when there is one, and `true` otherwise.
    fn contains(&self, state: &Self::State) -> bool {
        self.index_count().is_none() || self.index_of(state).is_some()
    }

    /// The number of dense indices, or `None` when the lattice has no dense index.
    fn index_count(&self) -> Option<usize> {
        None
    }

    /// The dense index of `state`, in `0..index_count`; `None` if the state is not in the lattice
    /// or the lattice has no dense index.
    fn index_of(&self, state: &Self::State) -> Option<usize> {
        let _ = state;
        None
    }

    /// The state whose dense index is `index`: the inverse of [`index_of`](Lattice::index_of).
    fn state_at(&self, index: usize) -> Option<Self::State> {
        let _ = index;
        None
    }
}

impl<L: Lattice + ?Sized> Lattice for &L {
    type State = L::State;
    type Edge = L::Edge;

    fn successors(&self, state: &Self::State, out: &mut Vec<(Self::State, Self::Edge)>) {
        (**self).successors(state, out);
    }
    fn contains(&self, state: &Self::State) -> bool {
        (**self).contains(state)
    }
    fn index_count(&self) -> Option<usize> {
        (**self).index_count()
    }
    fn index_of(&self, state: &Self::State) -> Option<usize> {
        (**self).index_of(state)
    }
    fn state_at(&self, index: usize) -> Option<Self::State> {
        (**self).state_at(index)
    }
}

/// The cost of edges: a true cost that may be expensive, and a cheap optimistic estimate.
///
/// [`cost`](Metric::cost) returns `Some(c)` with `c` finite and non-negative, or `None` when the
/// edge cannot be traversed (`Some(f64::INFINITY)` is read as `None` too). A NaN or negative cost
/// stops the search with [`SearchError::InvalidCost`]. It takes `&mut self` so that a metric can
/// cache what it computed; algorithms count every call in [`Stats::edge_evaluations`].
///
/// [`estimate`](Metric::estimate) must never exceed the true cost (and should be much cheaper);
/// it is for lazy algorithms ([`LraStar`]), which order their work by it before they pay for
/// [`cost`](Metric::cost). Dijkstra and A\* do not call it. Its default, zero, is always
/// optimistic.
///
/// # Route-dependent metrics
///
/// A metric whose costs out of a state depend on the route the search took to it (data of a
/// state computed from its parent's, as with a solver seeded by the parent's answer) says so
/// with [`route_dependent`](Metric::route_dependent); the searches then call
/// [`settle`](Metric::settle) with each state and its parent just before they expand it. Such a
/// metric is not a fixed graph: optimality guarantees and edge caching do not apply.
pub trait Metric<S, E> {
    /// The true cost of the edge `from → to`, or `None` if it cannot be traversed.
    fn cost(&mut self, from: &S, to: &S, edge: E) -> Option<f64>;

    /// A cheap lower bound on [`cost`](Metric::cost); zero by default. `f64::INFINITY` says
    /// that the edge is certain not to be traversable: lazy searches drop it without
    /// evaluating it. NaN or a negative value stops them with
    /// [`SearchError::InvalidEstimate`].
    fn estimate(&self, from: &S, to: &S, edge: E) -> f64 {
        let _ = (from, to, edge);
        0.0
    }

    /// A lower bound on every finite [`cost`](Metric::cost): finite, non-negative, and 0 by
    /// default.
    ///
    /// A positive bound lets Dijkstra pop its queue band by band instead of in exact order
    /// ([`QueueKind::Buckets`]), which is about a third faster on grids. The searches hold the
    /// metric to it: a cost below it stops them with [`SearchError::CostBelowMinimum`].
    fn min_cost(&self) -> f64 {
        0.0
    }

    /// Whether costs out of a state depend on the route to it; `false` by default.
    fn route_dependent(&self) -> bool {
        false
    }

    /// Tells a [route-dependent](Metric::route_dependent) metric that `state` is about to be
    /// expanded with `parent` (`None` for the start) as its predecessor. Does nothing by default.
    fn settle(&mut self, state: &S, parent: Option<&S>) {
        let _ = (state, parent);
    }

    /// The work this metric has done since it was built; the searches report the part done
    /// during a search in [`Stats::metric`]. All zero by default.
    fn stats(&self) -> MetricStats {
        MetricStats::default()
    }
}

impl<S, E, M: Metric<S, E> + ?Sized> Metric<S, E> for &mut M {
    fn cost(&mut self, from: &S, to: &S, edge: E) -> Option<f64> {
        (**self).cost(from, to, edge)
    }
    fn estimate(&self, from: &S, to: &S, edge: E) -> f64 {
        (**self).estimate(from, to, edge)
    }
    fn min_cost(&self) -> f64 {
        (**self).min_cost()
    }
    fn route_dependent(&self) -> bool {
        (**self).route_dependent()
    }
    fn settle(&mut self, state: &S, parent: Option<&S>) {
        (**self).settle(state, parent);
    }
    fn stats(&self) -> MetricStats {
        (**self).stats()
    }
}

/// Counters of the work a metric did: what it computed, what it answered from its caches.
///
/// Searches report the difference over one search in [`Stats::metric`]. These are the counters
/// every metric can have; a metric with work of its own to count (an inner solver's calls, say)
/// keeps those counters itself, beside these.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[non_exhaustive]
pub struct MetricStats {
    /// Edge costs computed (not answered from an edge cache).
    pub edge_computations: u64,
    /// Edge costs answered from an edge cache ([`EdgeCache`]).
    pub edge_cache_hits: u64,
    /// Per-state data computed (whatever a metric works out once per state and caches).
    pub node_computations: u64,
    /// Per-state data answered from the metric's cache.
    pub node_cache_hits: u64,
    /// Time spent in those computations (a metric may leave out cheap formulas, whose clock
    /// reads would cost more than the formula).
    #[cfg_attr(
        feature = "serde",
        serde(rename = "evaluation_time_seconds", serialize_with = "seconds")
    )]
    pub evaluation_time: Duration,
}

impl MetricStats {
    /// The work of two metrics together.
    #[must_use]
    pub fn plus(&self, other: &Self) -> Self {
        Self {
            edge_computations: self.edge_computations + other.edge_computations,
            edge_cache_hits: self.edge_cache_hits + other.edge_cache_hits,
            node_computations: self.node_computations + other.node_computations,
            node_cache_hits: self.node_cache_hits + other.node_cache_hits,
            evaluation_time: self.evaluation_time + other.evaluation_time,
        }
    }

    /// The work done since `earlier`, a snapshot of the same metric.
    #[must_use]
    pub fn since(&self, earlier: &Self) -> Self {
        Self {
            edge_computations: self.edge_computations - earlier.edge_computations,
            edge_cache_hits: self.edge_cache_hits - earlier.edge_cache_hits,
            node_computations: self.node_computations - earlier.node_computations,
            node_cache_hits: self.node_cache_hits - earlier.node_cache_hits,
            evaluation_time: self.evaluation_time.saturating_sub(earlier.evaluation_time),
        }
    }
}

/// What a heuristic promises about the true cost to go `h*`.
///
/// With `c(u, v)` the cost of an edge and `h(goal) = 0`:
/// - *admissible*: `h(u) ≤ h*(u)` for every state, so A\* returns an optimal path;
/// - *consistent*: `h(u) ≤ c(u, v) + h(v)` for every edge, which implies admissible, and lets A\*
///   skip states it has already expanded without evaluating the edge to them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Admissibility {
    /// Consistent, and therefore admissible.
    Consistent,
    /// Admissible but not (known to be) consistent: A\* re-opens states when it finds a shorter
    /// route to them, and stays optimal.
    Admissible,
    /// May overestimate: A\* returns a path, not necessarily an optimal one.
    Inadmissible,
    /// Not stated (closures, see [`FnHeuristic`]): A\* treats it as [`Admissible`](Admissibility::Admissible) and
    /// re-opens states; optimality is the caller's promise.
    Unknown,
}

impl Admissibility {
    /// Whether the heuristic is consistent, so that expanded states never need re-opening.
    #[must_use]
    pub const fn is_consistent(self) -> bool {
        matches!(self, Self::Consistent)
    }

    /// Whether the heuristic never overestimates.
    #[must_use]
    pub const fn is_admissible(self) -> bool {
        matches!(self, Self::Consistent | Self::Admissible)
    }
}

/// An estimate of the cost from a state to the goal.
///
/// [`estimate`](Heuristic::estimate) returns a non-negative value, or `f64::INFINITY` for a state
/// from which the goal cannot be reached (A\* then never queues it); NaN or a negative value stops
/// the search with [`SearchError::InvalidHeuristic`]. A\* calls it once per state it reaches and
/// keeps the value.
pub trait Heuristic<S> {
    /// The estimated cost from `state` to the goal.
    fn estimate(&mut self, state: &S) -> f64;

    /// What this heuristic promises. Each heuristic must say; tests check what it says.
    fn admissibility(&self) -> Admissibility;
}

impl<S, H: Heuristic<S> + ?Sized> Heuristic<S> for &mut H {
    fn estimate(&mut self, state: &S) -> f64 {
        (**self).estimate(state)
    }
    fn admissibility(&self) -> Admissibility {
        (**self).admissibility()
    }
}

/// A closure as a [`Heuristic`], with the admissibility its author declares.
///
/// # Example
///
/// ```
/// use covplan::search::{Admissibility, FnHeuristic, Heuristic};
///
/// let mut h = FnHeuristic::declared(|&x: &i32| f64::from((10 - x).abs()), Admissibility::Consistent);
/// assert_eq!(h.estimate(&4), 6.0);
/// assert!(h.admissibility().is_consistent());
/// ```
#[derive(Clone, Copy, Debug)]
pub struct FnHeuristic<F> {
    estimate: F,
    admissibility: Admissibility,
}

impl<F> FnHeuristic<F> {
    /// `estimate` as a heuristic of [unknown](Admissibility::Unknown) admissibility.
    pub fn new(estimate: F) -> Self {
        Self::declared(estimate, Admissibility::Unknown)
    }

    /// `estimate` as a heuristic whose author promises `admissibility`.
    pub fn declared(estimate: F, admissibility: Admissibility) -> Self {
        Self {
            estimate,
            admissibility,
        }
    }
}

impl<S, F: FnMut(&S) -> f64> Heuristic<S> for FnHeuristic<F> {
    fn estimate(&mut self, state: &S) -> f64 {
        (self.estimate)(state)
    }
    fn admissibility(&self) -> Admissibility {
        self.admissibility
    }
}

/// The zero heuristic: A\* with it is Dijkstra's algorithm. Consistent.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Zero;

impl<S> Heuristic<S> for Zero {
    fn estimate(&mut self, _state: &S) -> f64 {
        0.0
    }
    fn admissibility(&self) -> Admissibility {
        Admissibility::Consistent
    }
}

/// Where a search may stop: a single state ([`GoalState`]) or any predicate (a closure).
pub trait Goal<S> {
    /// Whether `state` is a goal.
    fn is_goal(&mut self, state: &S) -> bool;
}

impl<S, F: FnMut(&S) -> bool> Goal<S> for F {
    fn is_goal(&mut self, state: &S) -> bool {
        self(state)
    }
}

/// The goal "reach this state".
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct GoalState<S>(pub S);

impl<S: PartialEq> Goal<S> for GoalState<S> {
    fn is_goal(&mut self, state: &S) -> bool {
        *state == self.0
    }
}

/// When a search gives up. Both limits are checked inside the search loop.
///
/// A limit of zero is rejected with [`SearchError::InvalidLimit`]: leave it `None` for "no limit".
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Limits {
    /// Stop with [`SearchError::ExpansionLimit`] before expanding more states than this.
    pub max_expansions: Option<u64>,
    /// Stop with [`SearchError::TimeLimit`] once the search has run this long. The clock is read
    /// every 256 expansions, so a search overruns by at most that much work.
    pub time_limit: Option<Duration>,
}

impl Limits {
    /// Checks that no limit is zero.
    pub(crate) fn validate<S>(&self) -> Result<(), SearchError<S>> {
        if self.max_expansions == Some(0) {
            return Err(SearchError::InvalidLimit {
                limit: LimitKind::MaxExpansions,
            });
        }
        if self.time_limit == Some(Duration::ZERO) {
            return Err(SearchError::InvalidLimit {
                limit: LimitKind::TimeLimit,
            });
        }
        Ok(())
    }
}

/// Serialises a duration as seconds.
///
/// # Errors
///
/// The serializer's.
#[cfg(feature = "serde")]
pub(crate) fn seconds<S: serde::Serializer>(
    duration: &Duration,
    serializer: S,
) -> Result<S::Ok, S::Error> {
    serializer.serialize_f64(duration.as_secs_f64())
}

/// Counters of the work a search did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[non_exhaustive]
pub struct Stats {
    /// States taken off the queue and expanded (their successors generated).
    pub expansions: u64,
    /// Successors generated by the lattice, over all expansions.
    pub generated: u64,
    /// Pushes onto the priority queue (with the decrease-key queue, pushes and decreases).
    pub heap_pushes: u64,
    /// Queue entries found out of date and skipped (lazy deletion): popped, or dropped by the
    /// radix and bucket queues when they re-file a bucket, so that queues popping in the same
    /// order can count differently.
    pub stale_pops: u64,
    /// Expanded states put back on the queue because a cheaper route to them was found (A\* with
    /// an inconsistent heuristic).
    pub reopened: u64,
    /// Calls to [`Metric::cost`].
    pub edge_evaluations: u64,
    /// Calls to [`Heuristic::estimate`].
    pub heuristic_evaluations: u64,
    /// Wall-clock time of the search.
    #[cfg_attr(
        feature = "serde",
        serde(rename = "elapsed_seconds", serialize_with = "seconds")
    )]
    pub elapsed: Duration,
    /// The metric's own counters over this search (all zero for metrics that keep none).
    pub metric: MetricStats,
    /// What only lazy searches ([`LraStar`], [`LazySp`]) do; all zero for the others.
    pub lazy: LazyStats,
}

impl Stats {
    /// The work of two searches together (one after the other: their times add up).
    #[must_use]
    pub fn plus(&self, other: &Self) -> Self {
        Self {
            expansions: self.expansions + other.expansions,
            generated: self.generated + other.generated,
            heap_pushes: self.heap_pushes + other.heap_pushes,
            stale_pops: self.stale_pops + other.stale_pops,
            reopened: self.reopened + other.reopened,
            edge_evaluations: self.edge_evaluations + other.edge_evaluations,
            heuristic_evaluations: self.heuristic_evaluations + other.heuristic_evaluations,
            elapsed: self.elapsed + other.elapsed,
            metric: self.metric.plus(&other.metric),
            lazy: self.lazy.plus(&other.lazy),
        }
    }
}

impl LazyStats {
    /// The work of two lazy searches together.
    #[must_use]
    pub fn plus(&self, other: &Self) -> Self {
        Self {
            frontier_pops: self.frontier_pops + other.frontier_pops,
            cache_hits: self.cache_hits + other.cache_hits,
            rewired: self.rewired + other.rewired,
            updated: self.updated + other.updated,
            reexpanded: self.reexpanded + other.reexpanded,
            kept_expanded: self.kept_expanded + other.kept_expanded,
            evaluation_time: self.evaluation_time + other.evaluation_time,
        }
    }
}

/// Counters of a lazy search ([`LraStar`], [`LazySp`]). Each search fills the counters that
/// apply to it and leaves the others zero.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[non_exhaustive]
pub struct LazyStats {
    /// Frontier vertices taken off their queue: the events that trigger edge evaluations.
    pub frontier_pops: u64,
    /// Times the search answered from its cache for an edge it had evaluated: [`LraStar`] when
    /// it generated the edge again (using the cached cost instead of the estimate),
    /// [`LazySp`] when its selector chose the edge again (instead of evaluating it again).
    pub cache_hits: u64,
    /// Vertices cut from the search tree and re-attached where they find an expanded parent:
    /// below an edge that turned out costlier than its estimate (or cheaper, or blocked), or
    /// below a vertex that found a cheaper parent.
    pub rewired: u64,
    /// Vertices whose count of unevaluated edges was decreased after an edge turned out to cost
    /// its estimate.
    pub updated: u64,
    /// Expansions of a vertex expanded before ([`LraStar`]; part of [`Stats::expansions`]): the
    /// tree repair keeps an expanded vertex expanded where its costs rise, and expands it again
    /// only where they fall or its path uses up the lookahead.
    pub reexpanded: u64,
    /// Rewired vertices that stayed expanded ([`LraStar`]): the repair offered their recorded
    /// out-edges again instead of listing their successors. Each costs the repair a pass over
    /// its out-edges, so this, not the expansions, measures the upkeep of a lookahead.
    pub kept_expanded: u64,
    /// Time spent in [`Metric::cost`] (the rest of [`Stats::elapsed`] is graph operations).
    #[cfg_attr(
        feature = "serde",
        serde(rename = "evaluation_time_seconds", serialize_with = "seconds")
    )]
    pub evaluation_time: Duration,
}

/// A path found by a search.
#[derive(Clone, Debug, PartialEq)]
pub struct Path<S> {
    /// The states from the start to the goal, both included.
    pub states: Vec<S>,
    /// The sum of the true edge costs along `states`.
    pub cost: f64,
    /// The work the search did to find it.
    pub stats: Stats,
}
