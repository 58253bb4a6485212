//! Focal search, A\*ε.

use std::collections::BTreeSet;

use super::queue::{Frontier, key_of};
use super::run::{
    BestFirst, Budget, Settings, chain_cost, dispatch, estimate, evaluate, extended, record_metric,
    settings_builder, settle,
};
use super::store::{NO_PARENT, Slot, Store};
use super::{
    Goal, Heuristic, Lattice, Limits, Metric, Path, SearchError, SearchSpace, Stats, Zero,
};

/// Focal search (A\*ε): a path within a factor `w` of the optimum, chosen by a second heuristic
/// among the states that could still lead to one.
///
/// The open list is kept in order of `f = g + h`. Its *focal* part holds the open states with
/// `f ≤ w · f_min`; the search expands the focal state with the smallest secondary estimate
/// `h_F` (ties to the smaller `f`, then the smaller slot). The secondary estimate is `h` itself
/// unless [`secondary`](Focal::secondary) gives another: with `h`, the search heads for the
/// states that look nearest the goal; with the number of edges to go, for short paths. A
/// cheaper route to a state expanded before re-opens it.
///
/// With an admissible `h` the path costs at most `w` times the optimum: when the goal is
/// chosen, its `g` is at most `w · f_min`, and `f_min` never exceeds the optimum. The secondary
/// heuristic needs no property at all.
///
/// The open and focal lists are ordered sets of the search's own, so the
/// [`queue`](Focal::queue) setting does not apply: leave it at its default.
///
/// # Complexity
///
/// `O((V + E) log V)` for the `V` states and `E` edges reached, more with re-openings; the
/// open and focal lists are ordered sets (`BTreeSet`), and a change of `f_min` moves the states
/// it brings into focus or out of it. Space: a record of 32 bytes per state reached and two set
/// entries per open state.
///
/// # Example
///
/// ```
/// use covplan::lattice::{Grid, GridDistance, Neighbourhood};
/// use covplan::search::{AStar, Focal, GoalState};
///
/// let grid = Grid::new([200, 200], Neighbourhood::Full)?.with_hashed_multipliers(3, 1.0..2.0)?;
/// let (start, goal) = (grid.cell([0, 0]).unwrap(), grid.cell([199, 150]).unwrap());
/// let optimum = AStar::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
///     .search(&start, GoalState(goal))?;
/// // The secondary estimate is the octile distance too: focal search runs towards the goal.
/// let focal = Focal::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
///     .weight(1.5)
///     .search(&start, GoalState(goal))?;
/// assert!(focal.cost <= 1.5 * optimum.cost + 1e-9);
/// assert!(focal.stats.expansions < optimum.stats.expansions);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// Reference: J. Pearl, J. H. Kim, "Studies in semi-admissible heuristics", *IEEE Trans. PAMI*
/// 4(4), 1982.
#[derive(Debug)]
pub struct Focal<'a, L, M, H, F = Zero> {
    lattice: &'a L,
    metric: M,
    heuristic: H,
    /// The secondary estimate; `None` for `h` itself.
    secondary: Option<F>,
    weight: f64,
    settings: Settings,
}

impl<'a, L, M, H> Focal<'a, L, M, H>
where
    L: Lattice,
    M: Metric<L::State, L::Edge>,
    H: Heuristic<L::State>,
{
    /// A search on `lattice` with edge costs from `metric`, bounded by `heuristic` and guided
    /// within the bound by it too; weight 2 unless set.
    pub fn new(lattice: &'a L, metric: M, heuristic: H) -> Self {
        Self {
            lattice,
            metric,
            heuristic,
            secondary: None,
            weight: 2.0,
            settings: Settings::default(),
        }
    }
}

impl<'a, L, M, H, F> Focal<'a, L, M, H, F>
where
    L: Lattice,
    M: Metric<L::State, L::Edge>,
    H: Heuristic<L::State>,
    F: Heuristic<L::State>,
{
    /// Chooses among the focal states by `secondary` instead of the heuristic (any estimate:
    /// it needs no property for the bound to hold).
    #[must_use]
    pub fn secondary<S: Heuristic<L::State>>(self, secondary: S) -> Focal<'a, L, M, H, S> {
        Focal {
            lattice: self.lattice,
            metric: self.metric,
            heuristic: self.heuristic,
            secondary: Some(secondary),
            weight: self.weight,
            settings: self.settings,
        }
    }

    /// The bound `w ≥ 1`: the focal list holds the open states with `f ≤ w · f_min`.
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

    /// Finds a path from `start` to a state that satisfies `goal`, within `w` of the optimum
    /// for an admissible heuristic.
    ///
    /// # Arguments
    ///
    /// * `start`: where the path begins; it must be in the lattice.
    /// * `goal`: a [`GoalState`](super::GoalState) or any `FnMut(&State) -> bool`. Both
    ///   heuristics should estimate towards it.
    ///
    /// # Returns
    ///
    /// The path (start and goal included), its cost and the search statistics.
    ///
    /// # Errors
    ///
    /// As [`AStar::search`](super::AStar::search); [`SearchError::InvalidHeuristic`] also for a
    /// NaN or negative secondary estimate.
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
            heuristic: &mut self.heuristic,
            secondary: self.secondary.as_mut(),
            weight: self.weight,
            goal,
            start,
            limits: self.settings.limits,
        };
        let result = dispatch(self.lattice, start, self.settings, run, space);
        record_metric(result, self.metric.stats().since(&before))
    }
}

/// What focal search keeps per state.
#[derive(Clone, Copy)]
struct Node {
    g: f64,
    /// The heuristic's value, NaN until computed.
    h: f64,
    /// The secondary estimate, NaN until computed.
    secondary: f64,
    parent: Slot,
    open: bool,
    expanded: bool,
}

impl Node {
    fn f(&self) -> f64 {
        self.g + self.h
    }
}

/// One call of [`Focal::search`].
struct Run<'r, L: Lattice, M, H, F, G> {
    lattice: &'r L,
    metric: &'r mut M,
    heuristic: &'r mut H,
    secondary: Option<&'r mut F>,
    weight: f64,
    goal: G,
    start: &'r L::State,
    limits: Limits,
}

/// The open list (by `f`) and its focal part (by the secondary estimate, then `f`), and the
/// threshold `w · f_min` the focal part was built for.
struct Lists {
    open: BTreeSet<(u64, Slot)>,
    focal: BTreeSet<(u64, u64, Slot)>,
    threshold: f64,
}

impl Lists {
    fn insert(&mut self, slot: Slot, node: &Node) {
        let f = key_of(node.f());
        self.open.insert((f, slot));
        if node.f() <= self.threshold {
            self.focal.insert((key_of(node.secondary), f, slot));
        }
    }

    fn remove(&mut self, slot: Slot, node: &Node) {
        let f = key_of(node.f());
        self.open.remove(&(f, slot));
        self.focal.remove(&(key_of(node.secondary), f, slot));
    }

    /// Brings the focal part to `w · f_min` for the open list's current `f_min`, moving the
    /// states between the old and the new threshold in or out.
    fn refocus<L: Lattice, St: Store<L, Node>>(&mut self, weight: f64, store: &mut St) {
        let Some(&(f_min, _)) = self.open.first() else {
            self.threshold = f64::NEG_INFINITY;
            return;
        };
        let threshold = weight * f64::from_bits(f_min);
        if threshold > self.threshold {
            let from = if self.threshold >= 0.0 {
                key_of(self.threshold) + 1
            } else {
                0
            };
            for &(f, slot) in self.open.range((from, 0)..) {
                if f64::from_bits(f) > threshold {
                    break;
                }
                let secondary = store.record(slot).secondary;
                self.focal.insert((key_of(secondary), f, slot));
            }
        } else if threshold < self.threshold {
            let old = self.threshold;
            let moved: Vec<(u64, Slot)> = self
                .open
                .range((key_of(threshold) + 1, 0)..)
                .take_while(|&&(f, _)| f64::from_bits(f) <= old)
                .copied()
                .collect();
            for (f, slot) in moved {
                let secondary = store.record(slot).secondary;
                self.focal.remove(&(key_of(secondary), f, slot));
            }
        }
        self.threshold = threshold;
    }
}

impl<L, M, H, F, G> BestFirst<L> for Run<'_, L, M, H, F, G>
where
    L: Lattice,
    M: Metric<L::State, L::Edge>,
    H: Heuristic<L::State>,
    F: Heuristic<L::State>,
    G: Goal<L::State>,
{
    type Record = Node;
    type Key = [u32; 3];
    const UNSEEN: Node = Node {
        g: f64::INFINITY,
        h: f64::NAN,
        secondary: f64::NAN,
        parent: NO_PARENT,
        open: false,
        expanded: false,
    };

    fn monotone(&self) -> bool {
        false
    }

    fn run<St, Q>(
        mut self,
        mut store: St,
        _queue: Q,
    ) -> Result<Path<L::State>, SearchError<L::State>>
    where
        St: Store<L, Node>,
        Q: Frontier<[u32; 3]>,
    {
        let lattice = self.lattice;
        let route_dependent = self.metric.route_dependent();
        let budget = Budget::start(self.limits, self.metric.min_cost())?;
        let mut stats = Stats::default();
        let mut successors = Vec::new();
        let mut reached = Vec::new();
        let mut lists = Lists {
            open: BTreeSet::new(),
            focal: BTreeSet::new(),
            threshold: f64::NEG_INFINITY,
        };
        let start =
            store
                .slot(lattice, self.start)
                .ok_or_else(|| SearchError::StartNotInLattice {
                    start: self.start.clone(),
                })?;
        let h = estimate(&mut self.heuristic, self.start, &mut stats, &budget)?;
        let secondary = match self.secondary.as_deref_mut() {
            Some(secondary) => estimate(secondary, self.start, &mut stats, &budget)?,
            None => h,
        };
        let node = Node {
            g: 0.0,
            h,
            secondary,
            open: h < f64::INFINITY,
            ..Self::UNSEEN
        };
        *store.record(start) = node;
        if node.open {
            lists.insert(start, &node);
            stats.heap_pushes += 1;
        } else if self.goal.is_goal(self.start) {
            budget.stop(&mut stats);
            return Ok(Path {
                states: vec![self.start.clone()],
                cost: 0.0,
                stats,
            });
        }
        loop {
            lists.refocus(self.weight, &mut store);
            let Some(&(_, _, slot)) = lists.focal.first() else {
                budget.stop(&mut stats);
                return Err(SearchError::NoPath { stats });
            };
            let node = *store.record(slot);
            lists.remove(slot, &node);
            let state = store.state(lattice, slot)?;
            if self.goal.is_goal(&state) {
                let states = store.trace(lattice, slot, |store, slot| store.record(slot).parent)?;
                budget.stop(&mut stats);
                // A re-opened parent can leave a state's `g` above its path's: price the path.
                let cost = if stats.reopened == 0 {
                    node.g
                } else {
                    chain_cost(lattice, self.metric, &states, &mut stats, &budget)?
                };
                return Ok(Path {
                    states,
                    cost,
                    stats,
                });
            }
            budget.check(&mut stats)?;
            if route_dependent {
                settle(self.metric, &store, lattice, &state, node.parent)?;
            }
            stats.expansions += 1;
            let record = store.record(slot);
            record.open = false;
            record.expanded = true;

            successors.clear();
            lattice.successors(&state, &mut successors);
            stats.generated += successors.len() as u64;
            store.open_successors(lattice, &state, &successors, false, &mut reached)?;
            self.relax(
                &mut store,
                &mut lists,
                (slot, node.g, &state),
                (&successors, &reached),
                &mut stats,
                &budget,
            )?;
        }
    }
}

impl<L, M, H, F, G> Run<'_, L, M, H, F, G>
where
    L: Lattice,
    M: Metric<L::State, L::Edge>,
    H: Heuristic<L::State>,
    F: Heuristic<L::State>,
{
    /// Relaxes the edges out of the expanded state in `slot` (cost `g_from`) to the `reached`
    /// ones of its `successors`, re-opening states that get cheaper.
    #[allow(
        clippy::type_complexity,
        reason = "the expanded state, and its successors"
    )]
    fn relax<St: Store<L, Node>>(
        &mut self,
        store: &mut St,
        lists: &mut Lists,
        (slot, g_from, state): (Slot, f64, &L::State),
        (successors, reached): (&[(L::State, L::Edge)], &[(Slot, u32)]),
        stats: &mut Stats,
        budget: &Budget,
    ) -> Result<(), SearchError<L::State>> {
        for &(next_slot, position) in reached {
            let (next, edge) = &successors[position as usize];
            let Some(cost) = evaluate(self.metric, (state, next, *edge), stats, budget)? else {
                continue;
            };
            let g = extended(g_from, cost, (state, next), stats, budget)?;
            let mut next_node = *store.record(next_slot);
            if g >= next_node.g {
                continue;
            }
            if next_node.h.is_nan() {
                next_node.h = estimate(self.heuristic, next, stats, budget)?;
                next_node.secondary = match self.secondary.as_deref_mut() {
                    Some(secondary) => estimate(secondary, next, stats, budget)?,
                    None => next_node.h,
                };
            }
            if next_node.h == f64::INFINITY {
                store.record(next_slot).h = f64::INFINITY;
                continue;
            }
            if next_node.open {
                lists.remove(next_slot, &next_node);
            }
            if next_node.expanded {
                stats.reopened += 1;
                next_node.expanded = false;
            }
            next_node.g = g;
            next_node.parent = slot;
            next_node.open = true;
            *store.record(next_slot) = next_node;
            lists.insert(next_slot, &next_node);
            stats.heap_pushes += 1;
        }
        Ok(())
    }
}
