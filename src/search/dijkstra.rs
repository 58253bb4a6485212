//! Dijkstra's algorithm.

use super::queue::{Frontier, key_of};
use super::run::{
    BestFirst, Budget, Settings, dispatch, evaluate, record_metric, settings_builder, settle,
};
use super::store::{NO_PARENT, Slot, Store};
use super::{Goal, Lattice, Limits, Metric, Path, SearchError, Stats};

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
/// # Complexity
///
/// `O((V + E) log V)` time for `V` states and `E` edges reached. Space: a record per state (a
/// `Vec` of 16 bytes per lattice state, allocated per search, when the lattice has a dense index)
/// and a queue entry of 16 bytes per improvement, `O(E)` at worst.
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
        let before = self.metric.stats();
        let run = Run {
            lattice: self.lattice,
            metric: &mut self.metric,
            goal,
            start,
            limits: self.settings.limits,
        };
        let result = dispatch(self.lattice, start, self.settings, run);
        record_metric(result, self.metric.stats().since(&before))
    }
}

/// What Dijkstra keeps per state.
#[derive(Clone, Copy)]
struct Node {
    /// The cheapest cost from the start found so far.
    g: f64,
    parent: Slot,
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
    type Record = Node;
    type Key = u64;
    const UNSEEN: Node = Node {
        g: f64::INFINITY,
        parent: NO_PARENT,
    };

    fn monotone(&self) -> bool {
        true
    }

    fn run<St, Q>(
        mut self,
        mut store: St,
        mut queue: Q,
    ) -> Result<Path<L::State>, SearchError<L::State>>
    where
        St: Store<L, Node>,
        Q: Frontier<u64>,
    {
        let lattice = self.lattice;
        let route_dependent = self.metric.route_dependent();
        let budget = Budget::start(self.limits);
        let mut stats = Stats::default();
        let mut successors = Vec::new();
        let mut open = Vec::new();

        let start =
            store
                .slot(lattice, self.start)
                .ok_or_else(|| SearchError::StartNotInLattice {
                    start: self.start.clone(),
                })?;
        *store.record(start) = Node {
            g: 0.0,
            parent: NO_PARENT,
        };
        queue.push(start, key_of(0.0));
        stats.heap_pushes += 1;

        while let Some((slot, key)) = queue.pop() {
            // Costs are non-negative, so a state's first pop carries its final cost and every
            // later one is stale. Testing the expanded bit instead of the record keeps a load
            // from the large record array off this path (measured: ~7% of the 2-D grid search).
            if store.expanded().contains(slot) {
                stats.stale_pops += 1;
                continue;
            }
            let g_here = f64::from_bits(key);
            debug_assert_eq!(
                key,
                key_of(store.record(slot).g),
                "first pop is not the best"
            );
            let state = store.state(lattice, slot)?;
            if self.goal.is_goal(&state) {
                budget.stop(&mut stats);
                let states = store.trace(lattice, slot, |node| node.parent)?;
                return Ok(Path {
                    states,
                    cost: g_here,
                    stats,
                });
            }
            budget.check(&mut stats)?;
            if route_dependent {
                let parent = store.record(slot).parent;
                settle(&mut self.metric, &store, lattice, &state, parent)?;
            }
            stats.expansions += 1;
            store.expanded().set(slot, true);

            successors.clear();
            lattice.successors(&state, &mut successors);
            stats.generated += successors.len() as u64;
            store.open_successors(lattice, &state, &successors, true, &mut open)?;
            for &(next_slot, position) in &open {
                let (next, edge) = &successors[position as usize];
                let next_g = store.record(next_slot).g;
                let Some(cost) =
                    evaluate(&mut self.metric, (&state, next, *edge), &mut stats, &budget)?
                else {
                    continue;
                };
                let g = g_here + cost;
                if g < next_g {
                    *store.record(next_slot) = Node { g, parent: slot };
                    queue.push(next_slot, key_of(g));
                    stats.heap_pushes += 1;
                }
            }
        }
        budget.stop(&mut stats);
        Err(SearchError::NoPath { stats })
    }
}
