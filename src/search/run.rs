//! What the loops of the best-first searches share: storage and queue selection, limits, and the
//! checks on values that come from user code.

use std::time::Instant;

use super::queue::{
    BucketQueue, DecreaseKeyQueue, Frontier, LazyHeap, QueueKind, RadixHeap, RadixKey,
};
use super::store::{DenseStore, HashStore, NO_PARENT, PagedStore, Slot, Store};
use super::{
    Heuristic, Lattice, Limits, Metric, MetricStats, Path, SearchError, SearchSpace, Stats,
};

/// A best-first search, generic over where it keeps its records and which queue it uses, so that
/// each combination is compiled separately and the hot loop has no dynamic dispatch.
pub(crate) trait BestFirst<L: Lattice> {
    /// The per-state record.
    type Record: Copy;
    /// The queue key.
    type Key: RadixKey;
    /// The record of a state not reached yet.
    const UNSEEN: Self::Record;

    /// Whether keys never decrease from one pop to the next, as a radix heap needs.
    fn monotone(&self) -> bool;

    /// The band width for [`QueueKind::Buckets`], if the search can use that queue;
    /// [`SearchError::InvalidMinimumCost`] for a metric whose minimum is invalid.
    fn bucket_width(&self) -> Result<Option<f64>, SearchError<L::State>> {
        Ok(None)
    }

    /// Runs the search.
    fn run<St, Q>(self, store: St, queue: Q) -> Result<Path<L::State>, SearchError<L::State>>
    where
        St: Store<L, Self::Record>,
        Q: Frontier<Self::Key>;
}

/// The most states for which a search without a [`SearchSpace`] allocates a record for every
/// state up front (24 MiB of A\* records per million states): one `Vec` is faster on a long
/// search than pages allocated on demand (measured in `docs/results/queries.md`), and on larger
/// lattices a one-off search pays only for the pages it reaches.
pub(crate) const DENSE_LIMIT: usize = 1 << 22;

/// Checks the inputs every search shares, then runs `search` on the queue `kind` with records by
/// dense index when `lattice` has one (paged in `space` when there is one, paged beyond
/// [`DENSE_LIMIT`] states, in one `Vec` otherwise) and a hash store otherwise.
pub(crate) fn dispatch<L: Lattice, A: BestFirst<L>>(
    lattice: &L,
    start: &L::State,
    settings: Settings,
    search: A,
    space: Option<&mut SearchSpace>,
) -> Result<Path<L::State>, SearchError<L::State>>
where
    A::Record: 'static,
    A::Key: 'static,
{
    settings.limits.validate()?;
    if !lattice.contains(start) {
        return Err(SearchError::StartNotInLattice {
            start: start.clone(),
        });
    }
    let kind = match (settings.queue, search.bucket_width()?) {
        (QueueKind::Auto | QueueKind::Buckets, Some(width)) => Queue::Buckets(width),
        (QueueKind::Buckets, None) => return Err(SearchError::QueueNeedsMinimumCost),
        (QueueKind::Auto, None) | (QueueKind::Radix, _) if search.monotone() => Queue::Radix,
        (QueueKind::Radix, _) => return Err(SearchError::QueueNeedsMonotoneKeys),
        (QueueKind::Auto, None) | (QueueKind::BinaryHeap, _) => Queue::BinaryHeap,
        (QueueKind::DecreaseKey, _) => Queue::DecreaseKey,
    };
    if lattice.index_count().is_some() {
        match space {
            Some(space) => run_in(space, lattice, kind, search),
            None if lattice.index_count() <= Some(DENSE_LIMIT) => {
                run_on(DenseStore::new(lattice, A::UNSEEN)?, kind, search)
            }
            None => run_on(&mut PagedStore::new(lattice, A::UNSEEN)?, kind, search),
        }
    } else {
        let store = HashStore::new(A::UNSEEN);
        run_on(store, kind, search)
    }
}

/// The queue a search runs on, with what it needs to be built.
#[derive(Clone, Copy)]
enum Queue {
    Buckets(f64),
    Radix,
    BinaryHeap,
    DecreaseKey,
}

fn run_on<L: Lattice, A: BestFirst<L>, St: Store<L, A::Record>>(
    store: St,
    queue: Queue,
    search: A,
) -> Result<Path<L::State>, SearchError<L::State>> {
    match queue {
        Queue::Buckets(width) => search.run(store, BucketQueue::new(width)),
        Queue::Radix => search.run(store, RadixHeap::new()),
        Queue::BinaryHeap => search.run(store, LazyHeap::new()),
        Queue::DecreaseKey => search.run(store, DecreaseKeyQueue::new()),
    }
}

/// [`run_on`] with the store and queue kept in `space` (a bucket queue given the search's band
/// width).
fn run_in<L: Lattice, A: BestFirst<L>>(
    space: &mut SearchSpace,
    lattice: &L,
    queue: Queue,
    search: A,
) -> Result<Path<L::State>, SearchError<L::State>>
where
    A::Record: 'static,
    A::Key: 'static,
{
    match queue {
        Queue::Buckets(width) => {
            let make = || BucketQueue::<A::Key>::new(width);
            let (store, queue) = space.parts(lattice, A::UNSEEN, make)?;
            queue.reset(width);
            search.run(store, queue)
        }
        Queue::Radix => {
            let (store, queue) = space.parts(lattice, A::UNSEEN, RadixHeap::<A::Key>::new)?;
            search.run(store, queue)
        }
        Queue::BinaryHeap => {
            let (store, queue) = space.parts(lattice, A::UNSEEN, LazyHeap::<A::Key>::new)?;
            search.run(store, queue)
        }
        Queue::DecreaseKey => {
            let (store, queue) =
                space.parts(lattice, A::UNSEEN, DecreaseKeyQueue::<A::Key>::new)?;
            search.run(store, queue)
        }
    }
}

/// What every search lets its caller set: the limits and the queue.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Settings {
    pub(crate) limits: Limits,
    pub(crate) queue: QueueKind,
}

/// `search_in`, the same for every search type with a `search_with(start, goal, space)`.
macro_rules! search_in {
    () => {
        /// [`search`](Self::search), keeping the per-state records in `space` for the next
        /// search: a query then costs what it touches, not the lattice's size. The result is the
        /// same, bit for bit.
        ///
        /// # Errors
        ///
        /// As [`search`](Self::search).
        pub fn search_in(
            &mut self,
            space: &mut $crate::search::SearchSpace,
            start: &L::State,
            goal: impl $crate::search::Goal<L::State>,
        ) -> Result<$crate::search::Path<L::State>, $crate::search::SearchError<L::State>> {
            self.search_with(start, goal, Some(space))
        }
    };
}
pub(crate) use search_in;

/// The builder methods for [`Settings`], shared by every search type with a `settings` field.
macro_rules! settings_builder {
    () => {
        $crate::search::run::limits_builder!();

        /// Chooses the priority queue.
        #[must_use]
        pub fn queue(mut self, queue: $crate::search::QueueKind) -> Self {
            self.settings.queue = queue;
            self
        }
    };
}
pub(crate) use settings_builder;

/// The builder methods for [`Limits`], for every search type with a `settings` field.
macro_rules! limits_builder {
    () => {
        /// Sets both limits at once.
        #[must_use]
        pub fn limits(mut self, limits: $crate::search::Limits) -> Self {
            self.settings.limits = limits;
            self
        }

        /// Stops with [`SearchError::ExpansionLimit`](crate::search::SearchError::ExpansionLimit)
        /// before expanding more than `max` states.
        #[must_use]
        pub fn max_expansions(mut self, max: u64) -> Self {
            self.settings.limits.max_expansions = Some(max);
            self
        }

        /// Stops with [`SearchError::TimeLimit`](crate::search::SearchError::TimeLimit) after
        /// running for `limit`.
        #[must_use]
        pub fn time_limit(mut self, limit: std::time::Duration) -> Self {
            self.settings.limits.time_limit = Some(limit);
            self
        }
    };
}
pub(crate) use limits_builder;

/// How often, in expansions, the clock is read for the time limit.
const CLOCK_PERIOD: u64 = 256;

/// The limits of one search, its clock, and the smallest edge cost its metric declares, which
/// [`evaluate`] holds every cost to.
pub(crate) struct Budget {
    started: Instant,
    limits: Limits,
    /// The bit pattern of the metric's [`min_cost`](Metric::min_cost).
    min_cost: u64,
}

impl Budget {
    /// Starts the clock, for a search whose metric declares `min_cost`;
    /// [`SearchError::InvalidMinimumCost`] unless it is finite and non-negative.
    pub(crate) fn start<S>(limits: Limits, min_cost: f64) -> Result<Self, SearchError<S>> {
        if !(0.0..f64::INFINITY).contains(&min_cost) {
            return Err(SearchError::InvalidMinimumCost { min_cost });
        }
        Ok(Self {
            started: Instant::now(),
            limits,
            // +0 for −0, so that the bit pattern orders with the costs.
            min_cost: (min_cost + 0.0).to_bits(),
        })
    }

    /// Whether another expansion is allowed; called before each one.
    #[inline]
    pub(crate) fn check<S>(&self, stats: &mut Stats) -> Result<(), SearchError<S>> {
        if let Some(limit) = self.limits.max_expansions
            && stats.expansions >= limit
        {
            self.stop(stats);
            return Err(SearchError::ExpansionLimit {
                limit,
                stats: *stats,
            });
        }
        if let Some(limit) = self.limits.time_limit
            && stats.expansions.is_multiple_of(CLOCK_PERIOD)
            && self.started.elapsed() >= limit
        {
            self.stop(stats);
            return Err(SearchError::TimeLimit {
                limit,
                stats: *stats,
            });
        }
        Ok(())
    }

    /// Records the elapsed time in `stats`.
    pub(crate) fn stop(&self, stats: &mut Stats) {
        stats.elapsed = self.started.elapsed();
    }
}

/// `g + cost`, the cost of a path extended by an edge, or [`SearchError::CostOverflow`] when
/// the sum of two finite costs is not finite.
#[expect(
    clippy::inline_always,
    reason = "called per edge or state in every search loop; measured faster inlined"
)]
#[inline(always)]
pub(crate) fn extended<S: Clone>(
    g: f64,
    cost: f64,
    (from, to): (&S, &S),
    stats: &mut Stats,
    budget: &Budget,
) -> Result<f64, SearchError<S>> {
    let sum = g + cost;
    if sum < f64::INFINITY {
        return Ok(sum);
    }
    budget.stop(stats);
    Err(SearchError::CostOverflow {
        from: from.clone(),
        to: to.clone(),
        stats: *stats,
    })
}

/// The true cost of the edge `from → to`, counted in `stats`: `Ok(None)` for an edge that cannot
/// be traversed, [`SearchError::InvalidCost`] for NaN or a negative cost,
/// [`SearchError::CostBelowMinimum`] for one below the metric's declared minimum.
#[expect(
    clippy::inline_always,
    reason = "called per edge or state in every search loop; measured faster inlined"
)]
#[inline(always)]
pub(crate) fn evaluate<S: Clone, E, M: Metric<S, E>>(
    metric: &mut M,
    (from, to, edge): (&S, &S, E),
    stats: &mut Stats,
    budget: &Budget,
) -> Result<Option<f64>, SearchError<S>> {
    stats.edge_evaluations += 1;
    let cost = metric.cost(from, to, edge);
    if let Some(c) = cost {
        // At least the minimum and finite, in one integer comparison: the bit patterns of the
        // non-negative numbers order as the numbers do, and infinity's is above all finite ones;
        // negative numbers and NaNs lie above it (in the sign bit or the mantissa), and so wrap
        // or stay out of range. The rest, −0 included, is the rare case.
        let bits = c.to_bits();
        if bits.wrapping_sub(budget.min_cost) < f64::INFINITY.to_bits() - budget.min_cost {
            return Ok(Some(c));
        }
    }
    match cost {
        None => Ok(None),
        Some(c) if c == f64::INFINITY => Ok(None),
        Some(c) if c == 0.0 && budget.min_cost == 0 => Ok(Some(0.0)),
        Some(cost) => {
            budget.stop(stats);
            let (from, to, stats) = (from.clone(), to.clone(), *stats);
            Err(if cost >= 0.0 {
                SearchError::CostBelowMinimum {
                    from,
                    to,
                    cost,
                    min_cost: f64::from_bits(budget.min_cost),
                    stats,
                }
            } else {
                SearchError::InvalidCost {
                    from,
                    to,
                    cost,
                    stats,
                }
            })
        }
    }
}

/// The heuristic's value at `state`, counted in `stats`; [`SearchError::InvalidHeuristic`] for
/// NaN or a negative value.
#[expect(
    clippy::inline_always,
    reason = "called per edge or state in every search loop; measured faster inlined"
)]
#[inline(always)]
pub(crate) fn estimate<S: Clone, H: Heuristic<S>>(
    heuristic: &mut H,
    state: &S,
    stats: &mut Stats,
    budget: &Budget,
) -> Result<f64, SearchError<S>> {
    stats.heuristic_evaluations += 1;
    let value = heuristic.estimate(state);
    if value >= 0.0 {
        Ok(value)
    } else {
        budget.stop(stats);
        Err(SearchError::InvalidHeuristic {
            state: state.clone(),
            value,
            stats: *stats,
        })
    }
}

/// `result` with `metric` recorded as the metric's work in its statistics (a path's, or an
/// error's that carries them).
pub(crate) fn record_metric<S>(
    mut result: Result<Path<S>, SearchError<S>>,
    metric: MetricStats,
) -> Result<Path<S>, SearchError<S>> {
    match &mut result {
        Ok(path) => path.stats.metric = metric,
        Err(error) => {
            if let Some(stats) = error.stats_mut() {
                stats.metric = metric;
            }
        }
    }
    result
}

/// Tells a route-dependent `metric` that `state` (in a slot whose parent is `parent`) is about to
/// be expanded.
pub(crate) fn settle<L: Lattice, R: Copy, St: Store<L, R>, M: Metric<L::State, L::Edge>>(
    metric: &mut M,
    store: &St,
    lattice: &L,
    state: &L::State,
    parent: Slot,
) -> Result<(), SearchError<L::State>> {
    let parent = if parent == NO_PARENT {
        None
    } else {
        Some(store.state(lattice, parent)?)
    };
    metric.settle(state, parent.as_ref());
    Ok(())
}

/// The cost of `states` as a chain of cheapest edges, each evaluated again: after a re-opening a
/// state's `g` can be older than its parent's (reached through the parent before the parent was
/// found cheaper, and not expanded since), so the path is cheaper than the goal's `g`.
pub(crate) fn chain_cost<L: Lattice, M: Metric<L::State, L::Edge>>(
    lattice: &L,
    metric: &mut M,
    states: &[L::State],
    stats: &mut Stats,
    budget: &Budget,
) -> Result<f64, SearchError<L::State>> {
    let mut successors = Vec::new();
    let mut total = 0.0;
    for pair in states.windows(2) {
        successors.clear();
        lattice.successors(&pair[0], &mut successors);
        let mut cheapest = f64::INFINITY;
        for (next, edge) in successors.drain(..) {
            if next == pair[1]
                && let Some(cost) = evaluate(metric, (&pair[0], &next, edge), stats, budget)?
            {
                cheapest = cheapest.min(cost);
            }
        }
        total += cheapest;
    }
    Ok(total)
}
