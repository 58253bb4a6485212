//! A\* and weighted A\*.

use super::queue::{FKey as Key, Frontier, f_key};
use super::run::{
    BestFirst, Budget, Settings, chain_cost, dispatch, estimate, evaluate, extended, record_metric,
    settings_builder, settle,
};
use super::store::{NO_PARENT, Slot, Store};
use super::{Goal, Heuristic, Lattice, Limits, Metric, Path, SearchError, SearchSpace, Stats};

/// A\*, and weighted A\* with a weight ε ≥ 1: a cheapest path to a goal, guided by a heuristic.
///
/// States are expanded in order of `f = g + ε·h`, where `g` is the cost from the start and `h`
/// the [`Heuristic`]'s estimate of the cost to go, computed once per state reached. The first
/// goal expanded ends the search.
///
/// * With ε = 1 (the default) and an admissible heuristic, the path is optimal.
/// * With ε > 1 it costs at most ε times the optimum, usually after far fewer expansions.
/// * A [consistent](super::Admissibility::Consistent) heuristic lets A\* skip edges into states
///   it has already expanded without evaluating them; with any other it re-opens such a state
///   when it finds a cheaper route to it (counted in [`Stats::reopened`]), which keeps both
///   guarantees for heuristics that are only admissible.
///
/// # Ties
///
/// Among equal `f`, the larger `g` (the state nearer the goal) is expanded first, with `g`
/// compared on the leading 32 bits of its `f64` (about six significant digits) so that a queue
/// entry fits in 16 bytes; remaining ties go to the smaller slot: the lattice's dense index when
/// it has one, the order of discovery otherwise. The result is the same on every run.
///
/// # Complexity
///
/// `O((V + E) log V)` time for the `V` states and `E` edges reached (with a consistent
/// heuristic; re-openings can add more). Space: a record of 24 bytes per state reached and a
/// queue entry of 16 bytes per improvement, `O(E)` at worst; where the records live is under
/// [Storage](super#storage).
///
/// # Example
///
/// ```
/// use covplan::lattice::{Grid, GridDistance, Neighbourhood};
/// use covplan::search::{AStar, GoalState};
///
/// let grid = Grid::new([100, 100], Neighbourhood::Full)?;
/// let (start, goal) = (grid.cell([0, 0]).unwrap(), grid.cell([99, 50]).unwrap());
/// let path = AStar::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
///     .search(&start, GoalState(goal))?;
/// // 50 diagonal steps and 49 straight ones.
/// assert!((path.cost - (50.0 * 2f64.sqrt() + 49.0)).abs() < 1e-9);
/// // The heuristic is exact on a uniform grid: only the path itself is expanded.
/// assert_eq!(path.stats.expansions, 99);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// Reference: P. E. Hart, N. J. Nilsson, B. Raphael, "A formal basis for the heuristic
/// determination of minimum cost paths", *IEEE Trans. SSC* 4(2), 1968; I. Pohl, "Heuristic search
/// viewed as path finding in a graph", *Artificial Intelligence* 1, 1970 (the weight).
#[derive(Debug)]
pub struct AStar<'a, L, M, H> {
    lattice: &'a L,
    metric: M,
    heuristic: H,
    weight: f64,
    settings: Settings,
}

impl<'a, L, M, H> AStar<'a, L, M, H>
where
    L: Lattice,
    M: Metric<L::State, L::Edge>,
    H: Heuristic<L::State>,
{
    /// A search on `lattice` with edge costs from `metric`, guided by `heuristic` (pass
    /// `&mut metric` to keep the metric).
    pub fn new(lattice: &'a L, metric: M, heuristic: H) -> Self {
        Self {
            lattice,
            metric,
            heuristic,
            weight: 1.0,
            settings: Settings::default(),
        }
    }

    /// Weighted A\*: orders states by `g + weight·h`. `weight` must be finite and ≥ 1; the path
    /// then costs at most `weight` times the optimum (for an admissible heuristic).
    #[must_use]
    pub fn weight(mut self, weight: f64) -> Self {
        self.weight = weight;
        self
    }

    settings_builder!();

    /// The metric, with whatever it has recorded.
    pub fn metric(&self) -> &M {
        &self.metric
    }

    /// Finds a path from `start` to a state that satisfies `goal`.
    ///
    /// # Arguments
    ///
    /// * `start`: where the path begins; it must be in the lattice.
    /// * `goal`: a [`GoalState`](super::GoalState) or any `FnMut(&State) -> bool`. The heuristic
    ///   should estimate the cost to it.
    ///
    /// # Returns
    ///
    /// The path (start and goal included), its cost and the search statistics.
    ///
    /// # Errors
    ///
    /// [`SearchError::NoPath`] when no goal is reachable, the limit errors when a limit is hit,
    /// [`SearchError::InvalidCost`] and [`SearchError::InvalidHeuristic`] for NaN or negative
    /// values, and the input errors ([`SearchError::InvalidWeight`],
    /// [`SearchError::StartNotInLattice`], [`SearchError::InvalidLimit`], ...).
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
        if !(self.weight.is_finite() && self.weight >= 1.0) {
            return Err(SearchError::InvalidWeight {
                weight: self.weight,
            });
        }
        let before = self.metric.stats();
        let run = Run {
            lattice: self.lattice,
            metric: &mut self.metric,
            skip_expanded: self.heuristic.admissibility().is_consistent(),
            heuristic: &mut self.heuristic,
            weight: self.weight,
            goal,
            start,
            limits: self.settings.limits,
        };
        let result = dispatch(self.lattice, start, self.settings, run, space);
        record_metric(result, self.metric.stats().since(&before))
    }
}

/// What A\* keeps per state.
#[derive(Clone, Copy)]
struct Node {
    /// The cheapest cost from the start found so far.
    g: f64,
    /// The heuristic's value, NaN until computed.
    h: f64,
    parent: Slot,
}

/// One call of [`AStar::search`].
struct Run<'r, L: Lattice, M, H, G> {
    lattice: &'r L,
    metric: &'r mut M,
    heuristic: &'r mut H,
    /// Whether edges into expanded states can be skipped (consistent heuristic).
    skip_expanded: bool,
    weight: f64,
    goal: G,
    start: &'r L::State,
    limits: Limits,
}

impl<L, M, H, G> Run<'_, L, M, H, G>
where
    L: Lattice,
    H: Heuristic<L::State>,
{
    /// The queue key of a record: the same bits at push and at pop for the same record, so a
    /// popped entry is current iff they match.
    #[inline]
    fn key(&self, g: f64, h: f64) -> Key {
        f_key(g + self.weight * h, g)
    }
}

impl<L, M, H, G> BestFirst<L> for Run<'_, L, M, H, G>
where
    L: Lattice,
    M: Metric<L::State, L::Edge>,
    H: Heuristic<L::State>,
    G: Goal<L::State>,
{
    type Record = Node;
    type Key = Key;
    const UNSEEN: Node = Node {
        g: f64::INFINITY,
        h: f64::NAN,
        parent: NO_PARENT,
    };

    fn monotone(&self) -> bool {
        // With a weight above 1, `g + weight * h` can drop along an edge even for a consistent h.
        self.skip_expanded && self.weight <= 1.0
    }

    fn run<St, Q>(
        mut self,
        mut store: St,
        mut queue: Q,
    ) -> Result<Path<L::State>, SearchError<L::State>>
    where
        St: Store<L, Node>,
        Q: Frontier<Key>,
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
        let h = estimate(&mut self.heuristic, self.start, &mut stats, &budget)?;
        *store.record(start) = Node {
            g: 0.0,
            h,
            parent: NO_PARENT,
        };
        if h < f64::INFINITY {
            queue.push(start, self.key(0.0, h));
            stats.heap_pushes += 1;
        } else if self.goal.is_goal(self.start) {
            // No goal beyond the start, but the start itself is one.
            budget.stop(&mut stats);
            return Ok(Path {
                states: vec![self.start.clone()],
                cost: 0.0,
                stats,
            });
        }

        while let Some((slot, key)) = queue.pop(
            |slot| store.expanded().contains(slot),
            &mut stats.stale_pops,
        ) {
            let node = *store.record(slot);
            if store.expanded().contains(slot) || key != self.key(node.g, node.h) {
                stats.stale_pops += 1;
                continue;
            }
            let state = store.state(lattice, slot)?;
            if self.goal.is_goal(&state) {
                let states = store.trace(lattice, slot, |store, slot| store.record(slot).parent)?;
                let cost = if stats.reopened == 0 {
                    node.g
                } else {
                    chain_cost(lattice, self.metric, &states, &mut stats, &budget)?
                };
                budget.stop(&mut stats);
                return Ok(Path {
                    states,
                    cost,
                    stats,
                });
            }
            budget.check(&mut stats)?;
            if route_dependent {
                settle(&mut self.metric, &store, lattice, &state, node.parent)?;
            }
            stats.expansions += 1;
            store.expanded().set(slot, true);

            successors.clear();
            lattice.successors(&state, &mut successors);
            stats.generated += successors.len() as u64;
            store.open_successors(lattice, &state, &successors, self.skip_expanded, &mut open)?;
            for &(next_slot, position) in &open {
                let (next, edge) = &successors[position as usize];
                let next_node = *store.record(next_slot);
                let Some(cost) =
                    evaluate(&mut self.metric, (&state, next, *edge), &mut stats, &budget)?
                else {
                    continue;
                };
                let g = extended(node.g, cost, (&state, next), &mut stats, &budget)?;
                if g >= next_node.g {
                    continue;
                }
                let h = if next_node.h.is_nan() {
                    estimate(&mut self.heuristic, next, &mut stats, &budget)?
                } else {
                    next_node.h
                };
                if h == f64::INFINITY {
                    // No goal beyond this state: remember that, never queue it.
                    store.record(next_slot).h = h;
                    continue;
                }
                if store.expanded().contains(next_slot) {
                    stats.reopened += 1;
                    store.expanded().set(next_slot, false);
                }
                *store.record(next_slot) = Node { g, h, parent: slot };
                queue.push(next_slot, self.key(g, h));
                stats.heap_pushes += 1;
            }
        }
        budget.stop(&mut stats);
        Err(SearchError::NoPath { stats })
    }
}
