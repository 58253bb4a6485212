//! Lifelong Planning A\* (LPA\*): a cheapest path kept up to date as edge costs change.

use super::queue::{Frontier, LazyHeap, key_of};
use super::run::{
    Budget, DENSE_LIMIT, Settings, estimate, evaluate, extended, limits_builder, record_metric,
};
use super::store::{DenseStore, HashStore, NO_PARENT, Slot, Store};
use super::{Heuristic, Lattice, Metric, Path, Predecessors, SearchError, State, Stats};

/// Lifelong Planning A\*: a cheapest path from a fixed start to a fixed goal that is repaired,
/// not searched again, when edge costs change.
///
/// The search keeps, for each state it has reached, its cost `g` and a one-step lookahead
/// `rhs(s) = min over predecessors p of g(p) + c(p, s)`. A state is consistent when the two
/// agree; the queue holds the inconsistent ones, ordered by
/// `[min(g, rhs) + h, min(g, rhs)]`. The first [`search`](Self::search) is an A\* (it expands
/// the same states). After [`edges_changed`](Self::edges_changed) reports edges whose cost
/// changed, the next search recomputes `rhs` at their ends and expands only the states whose
/// cost the change affects, with their keys below the goal's.
///
/// Edge costs must be above zero, and large enough to change a path's cost in floating point
/// ([`SearchError::ZeroCost`] otherwise): with a cycle of zero-cost edges, the states on it could
/// keep each other at a cost that has risen. An error (a bad cost or heuristic value) loses
/// nothing: the next search finishes the expansion it stopped.
///
/// Between searches the caller changes the costs: the lattice and metric are passed to each
/// search, not kept. Every changed edge must be reported, and the heuristic must stay
/// [consistent](super::Admissibility::Consistent) for the new costs (costs that only rise keep a
/// consistent heuristic consistent). The lattice's states and successors must not change, only
/// the costs; an edge that becomes untraversable is one whose cost became infinite.
///
/// # Complexity
///
/// The first search: A\*'s, `O((V + E) log V)`. A repair: `O(k · d)` edge evaluations to
/// recompute `rhs` at the `k` changed edges' ends, then an A\*-like search over the affected
/// states, each expanded at most twice, with `rhs` recomputed over the `d` predecessors of each
/// state whose best predecessor got dearer. A record of 32 bytes per state reached (for the whole
/// lattice up front when it has a dense index of at most 2^22 states), kept between searches.
///
/// # Example
///
/// ```
/// use covplan::lattice::{Grid, GridDistance, Neighbourhood};
/// use covplan::search::Lpa;
///
/// let mut grid = Grid::new([50, 50], Neighbourhood::Full)?.with_hashed_multipliers(3, 1.0..2.0)?;
/// let (start, goal) = (grid.cell([0, 25]).unwrap(), grid.cell([49, 25]).unwrap());
/// let mut lpa = Lpa::new(&grid, start, goal)?;
/// let first = lpa.search(&grid, grid.metric(), GridDistance::new(&grid, goal))?;
/// // Block a cell near the end of the path, report the edges it changed, and repair.
/// let blocked = first.states[first.states.len() - 5];
/// lpa.edges_changed(grid.edges_through(blocked));
/// grid.set_multiplier(blocked, f64::INFINITY)?;
/// let repaired = lpa.search(&grid, grid.metric(), GridDistance::new(&grid, goal))?;
/// assert!(!repaired.states.contains(&blocked));
/// assert!(repaired.cost > first.cost);
/// assert!(repaired.stats.expansions < first.stats.expansions);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// Reference: S. Koenig, M. Likhachev, D. Furcy, "Lifelong Planning A\*", *Artificial
/// Intelligence* 155(1–2), 2004.
pub struct Lpa<S> {
    start: S,
    goal: S,
    /// The lattice's index count when the search was built: a resumed search checks it.
    index_count: Option<usize>,
    records: Records<S>,
    slots: [Slot; 2],
    queue: LazyHeap<Key>,
    /// Reported edges not yet taken into account (the last first).
    changed: Vec<(S, S)>,
    /// Whether the start has been queued (by the first search).
    started: bool,
    /// A state whose expansion an error stopped, to be finished by the next search.
    interrupted: Option<Slot>,
    settings: Settings,
}

impl<S: std::fmt::Debug> std::fmt::Debug for Lpa<S> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Lpa")
            .field("start", &self.start)
            .field("goal", &self.goal)
            .field("queued", &self.queue.len())
            .field("changed", &self.changed.len())
            .finish_non_exhaustive()
    }
}

/// The queue key `[min(g, rhs) + h, min(g, rhs)]`, as bit patterns.
type Key = [u64; 2];

#[derive(Clone, Copy)]
struct Node {
    g: f64,
    rhs: f64,
    /// The heuristic's value, NaN until computed.
    h: f64,
    /// The predecessor that gives `rhs`.
    parent: Slot,
}

const UNSEEN: Node = Node {
    g: f64::INFINITY,
    rhs: f64::INFINITY,
    h: f64::NAN,
    parent: NO_PARENT,
};

impl Node {
    fn key(&self) -> Key {
        let least = self.g.min(self.rhs);
        [key_of(least + self.h), key_of(least)]
    }

    #[expect(
        clippy::float_cmp,
        reason = "consistency is the exact equality of two stored values"
    )]
    fn consistent(&self) -> bool {
        self.g == self.rhs
    }
}

/// The records: by dense index, or in a hash store.
enum Records<S> {
    Dense(DenseStore<Node>),
    Hashed(HashStore<S, Node>),
}

macro_rules! with_store {
    ($records:expr, $store:ident => $body:expr) => {
        match $records {
            Records::Dense($store) => $body,
            Records::Hashed($store) => $body,
        }
    };
}

impl<L: Lattice> Store<L, Node> for Records<L::State> {
    fn slot(&mut self, lattice: &L, state: &L::State) -> Option<Slot> {
        with_store!(self, store => Store::<L, Node>::slot(store, lattice, state))
    }
    fn record(&mut self, slot: Slot) -> &mut Node {
        with_store!(self, store => Store::<L, Node>::record(store, slot))
    }
    fn expanded(&mut self) -> &mut super::store::Bits {
        with_store!(self, store => Store::<L, Node>::expanded(store))
    }
    fn state(&self, lattice: &L, slot: Slot) -> Result<L::State, SearchError<L::State>> {
        with_store!(self, store => Store::<L, Node>::state(store, lattice, slot))
    }
    fn parent(&mut self, slot: Slot) -> &mut Slot {
        with_store!(self, store => Store::<L, Node>::parent(store, slot))
    }
}

impl<S: State> Lpa<S> {
    /// An incremental search from `start` to `goal` on `lattice` (which fixes the states; the
    /// costs come with each [`search`](Self::search)).
    ///
    /// # Errors
    ///
    /// [`SearchError::StartNotInLattice`], [`SearchError::GoalNotInLattice`], or
    /// [`SearchError::LatticeTooLarge`] for a dense index the records cannot be allocated for.
    pub fn new<L>(lattice: &L, start: S, goal: S) -> Result<Self, SearchError<S>>
    where
        L: Predecessors<State = S>,
    {
        if !lattice.contains(&start) {
            return Err(SearchError::StartNotInLattice { start });
        }
        if !lattice.contains(&goal) {
            return Err(SearchError::GoalNotInLattice { goal });
        }
        let mut records = match lattice.index_count() {
            Some(count) if count <= DENSE_LIMIT => {
                Records::Dense(DenseStore::new(lattice, UNSEEN)?)
            }
            _ => Records::Hashed(HashStore::new(UNSEEN)),
        };
        // Both ends are in the lattice (checked above); only a full hash store refuses.
        let mut slot = |state: &S| {
            Store::<L, Node>::slot(&mut records, lattice, state).ok_or(
                SearchError::LatticeTooLarge {
                    count: NO_PARENT as usize,
                },
            )
        };
        let slots = [slot(&start)?, slot(&goal)?];
        Store::<L, Node>::record(&mut records, slots[0]).rhs = 0.0;
        Ok(Self {
            start,
            goal,
            index_count: lattice.index_count(),
            records,
            slots,
            queue: LazyHeap::new(),
            changed: Vec::new(),
            started: false,
            interrupted: None,
            settings: Settings::default(),
        })
    }

    limits_builder!();

    /// Reports edges `from → to` whose cost has changed (or will have changed by the next
    /// [`search`](Self::search)), in either direction, including edges that became
    /// untraversable or traversable again. Reporting an edge that did not change costs a little
    /// work and changes nothing.
    pub fn edges_changed(&mut self, edges: impl IntoIterator<Item = (S, S)>) {
        self.changed.extend(edges);
    }

    /// A cheapest path from the start to the goal under the costs of `metric` now, reusing
    /// everything the previous searches established that the reported changes left valid.
    ///
    /// # Arguments
    ///
    /// * `lattice`: the lattice the search was built on (its costs may differ, its states not).
    /// * `metric`: today's costs.
    /// * `heuristic`: a consistent estimate of the cost to the goal; its values are computed once
    ///   per state and kept between searches.
    ///
    /// # Returns
    ///
    /// The path, its cost, and the work of this search alone. A search stopped by a limit loses
    /// nothing: the next one continues from where it stopped.
    ///
    /// # Errors
    ///
    /// [`SearchError::NoPath`], the limit errors, [`SearchError::InvalidCost`] and
    /// [`SearchError::InvalidHeuristic`] for NaN or negative values,
    /// [`SearchError::ZeroCost`] for an edge that does not lengthen a path,
    /// [`SearchError::HeuristicNotConsistent`], [`SearchError::RouteDependentMetric`],
    /// [`SearchError::LatticeChanged`] for a lattice with another index, and
    /// [`SearchError::UnindexedSuccessor`] for a reported edge whose end the lattice does not
    /// hold.
    pub fn search<L, M, H>(
        &mut self,
        lattice: &L,
        mut metric: M,
        mut heuristic: H,
    ) -> Result<Path<S>, SearchError<S>>
    where
        L: Predecessors<State = S>,
        M: Metric<S, L::Edge>,
        H: Heuristic<S>,
    {
        self.settings.limits.validate()?;
        let declared = heuristic.admissibility();
        if !declared.is_consistent() {
            return Err(SearchError::HeuristicNotConsistent {
                search: "LPA*",
                which: "forward",
                declared,
            });
        }
        if metric.route_dependent() {
            return Err(SearchError::RouteDependentMetric);
        }
        if lattice.index_count() != self.index_count {
            return Err(SearchError::LatticeChanged {
                expected: self.index_count,
                found: lattice.index_count(),
            });
        }
        let before = metric.stats();
        let budget = Budget::start(self.settings.limits, metric.min_cost())?;
        let mut run = Run {
            lattice,
            metric: &mut metric,
            heuristic: &mut heuristic,
            budget,
            stats: Stats::default(),
            neighbours: Vec::new(),
            slots: Vec::new(),
        };
        let result = self.repair(&mut run).and_then(|()| self.trace(&mut run));
        let result = result.map(|(states, cost)| Path {
            states,
            cost,
            stats: run.stats,
        });
        record_metric(result, run.metric.stats().since(&before))
    }

    /// Takes the reported changes into account, then expands until the goal is consistent and
    /// no queued key is below its key.
    fn repair<L, M, H>(&mut self, run: &mut Run<'_, L, M, H>) -> Result<(), SearchError<S>>
    where
        L: Predecessors<State = S>,
        M: Metric<S, L::Edge>,
        H: Heuristic<S>,
    {
        let [start, goal] = self.slots;
        if !self.started {
            self.queue_if_inconsistent(run, start)?;
            self.started = true;
        }
        // Each state's `rhs` is recomputed once however many of its edges were reported; the
        // expanded bits (which LPA* does not otherwise use) mark the states done.
        let mut marked = Vec::new();
        let taken = self.take_changes(run, &mut marked);
        for &slot in &marked {
            Store::<L, Node>::expanded(&mut self.records).set(slot, false);
        }
        taken?;
        if self.record(run, goal).h.is_nan() {
            let h = estimate(&mut run.heuristic, &self.goal, &mut run.stats, &run.budget)?;
            self.record(run, goal).h = h;
        }
        // An expansion that an error stopped half-way is finished first: both halves can run
        // again.
        if let Some(slot) = self.interrupted.take() {
            self.update_successors(run, slot)?;
        }
        while let Some((slot, key)) = self.current_top(run) {
            let goal_node = *self.record(run, goal);
            if key >= goal_node.key() && goal_node.consistent() {
                break;
            }
            run.budget.check(&mut run.stats)?;
            self.queue.pop(|_| false, &mut 0);
            run.stats.expansions += 1;
            let record = self.record(run, slot);
            // Over-consistent: its cost fell to `rhs`. Under-consistent: it rose, and is unknown
            // until `rhs` is recomputed.
            record.g = if record.g > record.rhs {
                record.rhs
            } else {
                f64::INFINITY
            };
            self.update_successors(run, slot)?;
        }
        Ok(())
    }

    /// Recomputes `rhs` at the end of every reported edge, marking each state in `marked`. The
    /// last reported change leaves the list only once it has been taken into account, so that
    /// an error (a bad cost) loses none.
    fn take_changes<L, M, H>(
        &mut self,
        run: &mut Run<'_, L, M, H>,
        marked: &mut Vec<Slot>,
    ) -> Result<(), SearchError<S>>
    where
        L: Predecessors<State = S>,
        M: Metric<S, L::Edge>,
        H: Heuristic<S>,
    {
        let start = self.slots[0];
        while let Some((from, to)) = self.changed.last() {
            let slot =
                Store::<L, Node>::slot(&mut self.records, run.lattice, to).ok_or_else(|| {
                    SearchError::UnindexedSuccessor {
                        from: from.clone(),
                        to: to.clone(),
                    }
                })?;
            let done = Store::<L, Node>::expanded(&mut self.records).contains(slot);
            if slot != start && !done {
                self.recompute(run, slot)?;
                self.queue_if_inconsistent(run, slot)?;
                Store::<L, Node>::expanded(&mut self.records).set(slot, true);
                marked.push(slot);
            }
            self.changed.pop();
        }
        Ok(())
    }

    /// After `slot`'s `g` changed: offers a fallen `g` to its successors, or has the successors
    /// whose best predecessor it was look again after a rise. Running it twice changes nothing
    /// more than running it once, so an expansion an error interrupts is run again in full.
    fn update_successors<L, M, H>(
        &mut self,
        run: &mut Run<'_, L, M, H>,
        slot: Slot,
    ) -> Result<(), SearchError<S>>
    where
        L: Predecessors<State = S>,
        M: Metric<S, L::Edge>,
        H: Heuristic<S>,
    {
        self.interrupted = Some(slot);
        let start = self.slots[0];
        let state = Store::<L, Node>::state(&self.records, run.lattice, slot)?;
        run.neighbours.clear();
        run.lattice.successors(&state, &mut run.neighbours);
        run.stats.generated += run.neighbours.len() as u64;
        self.slots_of(run, &state)?;
        let g = self.record(run, slot).g;
        if g < f64::INFINITY {
            for position in 0..run.neighbours.len() {
                let next = run.slots[position];
                if next == start {
                    continue;
                }
                let (to, edge) = &run.neighbours[position];
                let ends = (&state, to, *edge);
                let Some(cost) = evaluate(&mut run.metric, ends, &mut run.stats, &run.budget)?
                else {
                    continue;
                };
                let through = lengthened(g, cost, ends, &mut run.stats, &run.budget)?;
                let record = self.record(run, next);
                if through < record.rhs {
                    record.rhs = through;
                    record.parent = slot;
                    self.queue_if_inconsistent(run, next)?;
                }
            }
        } else {
            self.queue_if_inconsistent(run, slot)?;
            let successors = std::mem::take(&mut run.slots);
            let result = successors.iter().try_for_each(|&next| {
                if next != start && self.record(run, next).parent == slot {
                    self.recompute(run, next)?;
                    self.queue_if_inconsistent(run, next)?;
                }
                Ok(())
            });
            run.slots = successors;
            result?;
        }
        self.interrupted = None;
        Ok(())
    }

    /// The slots of `run.neighbours`, into `run.slots`.
    fn slots_of<L, M, H>(
        &mut self,
        run: &mut Run<'_, L, M, H>,
        from: &S,
    ) -> Result<(), SearchError<S>>
    where
        L: Predecessors<State = S>,
    {
        run.slots.clear();
        for (next, _) in &run.neighbours {
            let slot =
                Store::<L, Node>::slot(&mut self.records, run.lattice, next).ok_or_else(|| {
                    SearchError::UnindexedSuccessor {
                        from: from.clone(),
                        to: next.clone(),
                    }
                })?;
            run.slots.push(slot);
        }
        Ok(())
    }

    /// Sets `rhs` of `slot` (not the start) to its best predecessor's `g` plus the edge.
    fn recompute<L, M, H>(
        &mut self,
        run: &mut Run<'_, L, M, H>,
        slot: Slot,
    ) -> Result<(), SearchError<S>>
    where
        L: Predecessors<State = S>,
        M: Metric<S, L::Edge>,
    {
        let state = Store::<L, Node>::state(&self.records, run.lattice, slot)?;
        run.neighbours.clear();
        run.lattice.predecessors(&state, &mut run.neighbours);
        let (mut rhs, mut parent) = (f64::INFINITY, NO_PARENT);
        for (before, edge) in &run.neighbours {
            let Some(before_slot) = Store::<L, Node>::slot(&mut self.records, run.lattice, before)
            else {
                return Err(SearchError::UnindexedSuccessor {
                    from: before.clone(),
                    to: state,
                });
            };
            let g = self.record(run, before_slot).g;
            // A self-loop never shortens a path, and would let a state's own stale cost
            // support it.
            if g == f64::INFINITY || before_slot == slot {
                continue;
            }
            let ends = (before, &state, *edge);
            let Some(cost) = evaluate(&mut run.metric, ends, &mut run.stats, &run.budget)? else {
                continue;
            };
            let through = lengthened(g, cost, ends, &mut run.stats, &run.budget)?;
            if through < rhs {
                (rhs, parent) = (through, before_slot);
            }
        }
        let record = self.record(run, slot);
        record.rhs = rhs;
        record.parent = parent;
        Ok(())
    }

    /// Queues `slot` if its `g` and `rhs` differ (computing its heuristic the first time).
    fn queue_if_inconsistent<L, M, H>(
        &mut self,
        run: &mut Run<'_, L, M, H>,
        slot: Slot,
    ) -> Result<(), SearchError<S>>
    where
        L: Predecessors<State = S>,
        H: Heuristic<S>,
    {
        let node = *self.record(run, slot);
        if node.consistent() {
            return Ok(());
        }
        let h = if node.h.is_nan() {
            let state = Store::<L, Node>::state(&self.records, run.lattice, slot)?;
            let h = estimate(&mut run.heuristic, &state, &mut run.stats, &run.budget)?;
            self.record(run, slot).h = h;
            h
        } else {
            node.h
        };
        // No goal beyond a state of infinite estimate: it is never worth expanding.
        if h < f64::INFINITY {
            let key = self.record(run, slot).key();
            self.queue.push(slot, key);
            run.stats.heap_pushes += 1;
        }
        Ok(())
    }

    /// The queue's smallest current entry, after dropping the stale ones on top.
    fn current_top<L, M, H>(&mut self, run: &mut Run<'_, L, M, H>) -> Option<(Slot, Key)>
    where
        L: Predecessors<State = S>,
    {
        while let Some((slot, key)) = self.queue.peek() {
            let node = *self.record(run, slot);
            if !node.consistent() && node.key() == key {
                return Some((slot, key));
            }
            self.queue.pop(|_| false, &mut 0);
            run.stats.stale_pops += 1;
        }
        None
    }

    /// The path to the goal along the predecessors that give each state its cost.
    fn trace<L, M, H>(
        &mut self,
        run: &mut Run<'_, L, M, H>,
    ) -> Result<(Vec<S>, f64), SearchError<S>>
    where
        L: Predecessors<State = S>,
    {
        run.budget.stop(&mut run.stats);
        let [start, goal] = self.slots;
        let cost = self.record(run, goal).g;
        if cost == f64::INFINITY {
            return Err(SearchError::NoPath { stats: run.stats });
        }
        // Marks the states traced in the expanded bits (which LPA* does not otherwise use) to
        // catch a cycle; a broken chain or a cycle means the successors changed unreported.
        let mut slots = vec![goal];
        let mut slot = goal;
        let mut broken = false;
        while slot != start {
            Store::<L, Node>::expanded(&mut self.records).set(slot, true);
            slot = self.record(run, slot).parent;
            if slot == NO_PARENT || Store::<L, Node>::expanded(&mut self.records).contains(slot) {
                broken = true;
                break;
            }
            slots.push(slot);
        }
        for &slot in &slots {
            Store::<L, Node>::expanded(&mut self.records).set(slot, false);
        }
        if broken {
            return Err(SearchError::SuccessorsChanged {
                state: self.goal.clone(),
            });
        }
        let states = slots
            .iter()
            .rev()
            .map(|&slot| Store::<L, Node>::state(&self.records, run.lattice, slot))
            .collect::<Result<_, _>>()?;
        Ok((states, cost))
    }

    fn record<'s, L, M, H>(&'s mut self, _run: &Run<'_, L, M, H>, slot: Slot) -> &'s mut Node
    where
        L: Predecessors<State = S>,
    {
        Store::<L, Node>::record(&mut self.records, slot)
    }
}

/// `g + cost`, the cost of a path extended by the edge `from → to`, as [`extended`] gives it,
/// with [`SearchError::ZeroCost`] when the sum is no more than `g`: a zero cost, or one too small
/// to change `g` in floating point.
fn lengthened<S: Clone, E>(
    g: f64,
    cost: f64,
    (from, to, _): (&S, &S, E),
    stats: &mut Stats,
    budget: &Budget,
) -> Result<f64, SearchError<S>> {
    let through = extended(g, cost, (from, to), stats, budget)?;
    if through > g {
        return Ok(through);
    }
    budget.stop(stats);
    Err(SearchError::ZeroCost {
        search: "LPA*",
        from: from.clone(),
        to: to.clone(),
        cost,
        stats: *stats,
    })
}

/// What one [`Lpa::search`] works with.
struct Run<'r, L: Lattice, M, H> {
    lattice: &'r L,
    metric: &'r mut M,
    heuristic: &'r mut H,
    budget: Budget,
    stats: Stats,
    neighbours: Vec<(L::State, L::Edge)>,
    slots: Vec<Slot>,
}
