//! Dijkstra's algorithm.

use super::queue::{CostFrom, Frontier, RadixKey};
use super::run::{
    BestFirst, Budget, Settings, dispatch, evaluate, extended, record_metric, settings_builder,
    settle,
};
use super::store::{NO_PARENT, Store};
use super::{Goal, Lattice, Limits, Metric, Path, SearchError, SearchSpace, Stats};

/// Dijkstra's algorithm: the cheapest path from a start to the nearest goal.
///
/// States are expanded in order of their cost from the start `g`; the first goal expanded is
/// reached by a cheapest path. An edge into a state that is already expanded is not evaluated
/// (its cost could not help), so the metric pays for fewer edges than the lattice generates.
///
/// Build it with [`new`](Dijkstra::new), set limits or the queue with the builder methods, then
/// call [`search`](Dijkstra::search) as often as you like.
///
/// # Ties
///
/// States of equal `g` are expanded in increasing slot order: the lattice's dense index when it
/// has one, the order of discovery otherwise. The result is the same on every run.
///
/// On a metric that declares a positive [`min_cost`](Metric::min_cost) δ, the default queue is
/// the bucket queue ([`QueueKind::Buckets`](super::QueueKind::Buckets)), which expands states in
/// bands of `g` δ/2 wide, each band newest first. The costs are the same bit for bit, and of
/// several goals the cheapest is returned (the lowest slot among equally cheap ones); only where
/// two paths to a state cost exactly the same can the path differ from the exact order's. Ask
/// for [`QueueKind::Radix`](super::QueueKind::Radix) to get the exact order.
///
/// # Complexity
///
/// `O((V + E) log V)` time for `V` states and `E` edges reached (the radix and bucket queues
/// bound the moves of an entry by the 11 digits of its key instead). Space: 8 bytes of `g` and 4
/// of parent per state reached, and a queue entry of 16 bytes per improvement, `O(E)` at worst;
/// where the records live is under [Storage](super#storage).
///
/// # Example
///
/// ```
/// use covplan::lattice::{Grid, Neighbourhood};
/// use covplan::search::{Dijkstra, GoalState};
///
/// let grid = Grid::new([10, 10], Neighbourhood::Orthogonal)?;
/// let (start, goal) = (grid.cell([0, 0]).unwrap(), grid.cell([9, 9]).unwrap());
/// let path = Dijkstra::new(&grid, grid.metric()).search(&start, GoalState(goal))?;
/// assert_eq!(path.cost, 18.0);
/// assert_eq!(path.states.len(), 19);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// Reference: E. W. Dijkstra, "A note on two problems in connexion with graphs", *Numerische
/// Mathematik* 1 (1959).
#[derive(Debug)]
pub struct Dijkstra<'a, L, M> {
    lattice: &'a L,
    metric: M,
    settings: Settings,
}

impl<'a, L: Lattice, M: Metric<L::State, L::Edge>> Dijkstra<'a, L, M> {
    /// A search on `lattice` with edge costs from `metric` (pass `&mut metric` to keep it).
    pub fn new(lattice: &'a L, metric: M) -> Self {
        Self {
            lattice,
            metric,
            settings: Settings::default(),
        }
    }

    settings_builder!();

    /// The metric, with whatever it has recorded.
    pub fn metric(&self) -> &M {
        &self.metric
    }

    /// Finds a cheapest path from `start` to a state that satisfies `goal`.
    ///
    /// # Arguments
    ///
    /// * `start`: where the path begins; it must be in the lattice.
    /// * `goal`: a [`GoalState`](super::GoalState) or any `FnMut(&State) -> bool`.
    ///
    /// # Returns
    ///
    /// The path (start and goal included), its cost and the search statistics.
    ///
    /// # Errors
    ///
    /// [`SearchError::NoPath`] when no goal is reachable, the limit errors when a limit is hit,
    /// [`SearchError::InvalidCost`] for a NaN or negative edge cost, and the input errors
    /// ([`SearchError::StartNotInLattice`], [`SearchError::InvalidLimit`], ...).
    pub fn search(
        &mut self,
        start: &L::State,
        goal: impl Goal<L::State>,
    ) -> Result<Path<L::State>, SearchError<L::State>> {
        self.search_with(start, goal, None)
    }

    crate::search::run::search_in!();

    fn search_with(
        &mut self,
        start: &L::State,
        goal: impl Goal<L::State>,
        space: Option<&mut SearchSpace>,
    ) -> Result<Path<L::State>, SearchError<L::State>> {
        let before = self.metric.stats();
        let run = Run {
            lattice: self.lattice,
            metric: &mut self.metric,
            goal,
            start,
            limits: self.settings.limits,
        };
        let result = dispatch(self.lattice, start, self.settings, run, space);
        record_metric(result, self.metric.stats().since(&before))
    }
}

/// One call of [`Dijkstra::search`].
struct Run<'r, L: Lattice, M, G> {
    lattice: &'r L,
    metric: &'r mut M,
    goal: G,
    start: &'r L::State,
    limits: Limits,
}

impl<L, M, G> BestFirst<L> for Run<'_, L, M, G>
where
    L: Lattice,
    M: Metric<L::State, L::Edge>,
    G: Goal<L::State>,
{
    /// The cheapest cost from the start found so far: 8 bytes, read on every edge. The parent
    /// travels in the queue key instead.
    type Record = f64;
    type Key = CostFrom;
    const UNSEEN: f64 = f64::INFINITY;

    fn monotone(&self) -> bool {
        true
    }

    fn bucket_width(&self) -> Result<Option<f64>, SearchError<L::State>> {
        let min_cost = self.metric.min_cost();
        if !(0.0..f64::INFINITY).contains(&min_cost) {
            return Err(SearchError::InvalidMinimumCost { min_cost });
        }
        // Below the smallest normal number the band index `cost / width` would overflow.
        let width = min_cost / 2.0;
        Ok((width >= f64::MIN_POSITIVE && !self.metric.route_dependent()).then_some(width))
    }

    fn run<St, Q>(
        mut self,
        mut store: St,
        mut queue: Q,
    ) -> Result<Path<L::State>, SearchError<L::State>>
    where
        St: Store<L, f64>,
        Q: Frontier<CostFrom>,
    {
        let lattice = self.lattice;
        let route_dependent = self.metric.route_dependent();
        let budget = Budget::start(self.limits, self.metric.min_cost())?;
        let mut stats = Stats::default();
        let mut successors = Vec::new();
        let mut open = Vec::new();

        let start =
            store
                .slot(lattice, self.start)
                .ok_or_else(|| SearchError::StartNotInLattice {
                    start: self.start.clone(),
                })?;
        *store.record(start) = 0.0;
        queue.push(start, CostFrom::new(0.0, NO_PARENT));
        stats.heap_pushes += 1;

        while let Some((slot, key)) = queue.pop(
            |slot| store.expanded().contains(slot),
            &mut stats.stale_pops,
        ) {
            // Costs are non-negative, so a state's first pop carries its final cost and every
            // later one is stale (with the bucket queue too: it pops a state's newest entry
            // first). Testing the expanded bit instead of the record keeps a load from the large
            // record array off this path (measured: ~7% of the 2-D grid search).
            if store.expanded().contains(slot) {
                stats.stale_pops += 1;
                continue;
            }
            let g_here = key.cost();
            debug_assert_eq!(key.primary(), store.record(slot).to_bits(), "pop not final");
            *store.parent(slot) = key.parent;
            let state = store.state(lattice, slot)?;
            if self.goal.is_goal(&state) {
                let (mut goal, mut cost) = (slot, g_here);
                if !Q::EXACT {
                    // A band comes out newest first, not in `(g, slot)` order: a cheaper goal,
                    // or one as cheap in a lower slot, may still be in it. Nowhere else: every
                    // state of the band has its final cost, and every edge out of the band
                    // leads past it.
                    while let Some((other, key)) = queue.pop_same_band() {
                        let current = key.primary() == store.record(other).to_bits();
                        stats.stale_pops += u64::from(!current);
                        if current
                            && (key.cost(), other) < (cost, goal)
                            && self.goal.is_goal(&store.state(lattice, other)?)
                        {
                            (goal, cost) = (other, key.cost());
                            *store.parent(other) = key.parent;
                        }
                    }
                }
                budget.stop(&mut stats);
                let states = store.trace(lattice, goal, |store, slot| *store.parent(slot))?;
                return Ok(Path {
                    states,
                    cost,
                    stats,
                });
            }
            budget.check(&mut stats)?;
            if route_dependent {
                settle(&mut self.metric, &store, lattice, &state, key.parent)?;
            }
            stats.expansions += 1;
            store.expanded().set(slot, true);

            successors.clear();
            lattice.successors(&state, &mut successors);
            stats.generated += successors.len() as u64;
            store.open_successors(lattice, &state, &successors, true, &mut open)?;
            for &(next_slot, position) in &open {
                let (next, edge) = &successors[position as usize];
                let next_g = *store.record(next_slot);
                let Some(cost) =
                    evaluate(&mut self.metric, (&state, next, *edge), &mut stats, &budget)?
                else {
                    continue;
                };
                let g = extended(g_here, cost, (&state, next), &mut stats, &budget)?;
                if g < next_g {
                    *store.record(next_slot) = g;
                    queue.push(next_slot, CostFrom::new(g, slot));
                    stats.heap_pushes += 1;
                }
            }
        }
        budget.stop(&mut stats);
        Err(SearchError::NoPath { stats })
    }
}
