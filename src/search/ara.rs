//! ARA\*, anytime repairing A\*.

use std::time::Duration;

use super::queue::{FKey as Key, Frontier, f_key, key_of};
use super::run::{
    BestFirst, Budget, Settings, dispatch, estimate, evaluate, extended, record_metric,
    settings_builder, settle,
};
use super::store::{NO_PARENT, Slot, Store};
use super::{Goal, Heuristic, Lattice, Limits, Metric, Path, SearchError, SearchSpace, Stats};

/// ARA\*, anytime repairing A\*: a first path fast under a large weight, then better paths as the
/// weight falls to 1, each with a proven bound on how far it is from the optimum.
///
/// Each iteration is a weighted A\* (`f = g + ε·h`) that stops as soon as the best goal's `f` is
/// at most the smallest `f` on the queue. Within an iteration a state is expanded at most once;
/// a cheaper route to a state expanded in it puts the state on the INCONS list instead of back on
/// the queue. The next iteration, with `ε` lowered by the step, starts from what the last one
/// left: the queue and INCONS, re-keyed under the new weight. It never searches from scratch.
///
/// After every iteration that finds a path or improves one, a [`BoundedSolution`] records its cost
/// and a bound: `cost / min(g + h)` over the queue and INCONS, which holds for every admissible
/// heuristic (every optimal path has a state there whose `g` is exact), and also at most `ε` for
/// a consistent one. The search ends when the bound reaches 1 (the path is optimal), when a
/// limit is hit after a first path (the best path so far is returned, the solutions say how
/// good it is), or with an error when no path exists or a limit comes first.
///
/// # Complexity
///
/// Each iteration is at most one weighted A\* over the states reached: `O((V + E) log V)` for the
/// `V` states and `E` edges reached, times the number of iterations (`(ε₀ − 1)/step + 1` at most,
/// and more only for an inconsistent heuristic, whose improvements at `ε = 1` can take further
/// rounds). Space: a record of 40 bytes per state reached, a queue entry of 16 bytes per
/// improvement of a state's cost, and the slots on the queue and INCONS listed again apart.
///
/// # Example
///
/// ```
/// use covplan::lattice::{Grid, GridDistance, Neighbourhood};
/// use covplan::search::{Ara, Dijkstra, GoalState};
///
/// // A wall across the middle of a 60 × 60 map, open at both ends.
/// let open = Grid::new([60, 60], Neighbourhood::Full)?;
/// let mut map = vec![true; open.len()];
/// for y in 5..55 {
///     map[open.cell([30, y]).unwrap().0 as usize] = false;
/// }
/// let grid = Grid::from_bitmap([60, 60], Neighbourhood::Full, &map)?;
/// let (start, goal) = (grid.cell([0, 30]).unwrap(), grid.cell([59, 30]).unwrap());
/// let mut ara = Ara::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
///     .initial_weight(3.0)
///     .weight_step(0.5);
/// let found = ara.search(&start, GoalState(goal))?;
/// let optimum = Dijkstra::new(&grid, grid.metric()).search(&start, GoalState(goal))?.cost;
/// // Every solution keeps its bound, and the last one is optimal.
/// for solution in &found.solutions {
///     assert!(solution.cost <= solution.bound * optimum + 1e-9);
/// }
/// assert!(found.complete);
/// assert!((found.path.cost - optimum).abs() < 1e-9);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// Reference: M. Likhachev, G. Gordon, S. Thrun, "ARA\*: Anytime A\* with provable bounds on
/// sub-optimality", *NIPS* 16, 2003.
#[derive(Debug)]
pub struct Ara<'a, L, M, H> {
    lattice: &'a L,
    metric: M,
    heuristic: H,
    initial_weight: f64,
    weight_step: f64,
    settings: Settings,
}

/// One solution of an anytime search.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct BoundedSolution {
    /// The path's cost.
    pub cost: f64,
    /// A proven bound on `cost / optimum` (∞ for an inadmissible heuristic, or a metric whose
    /// costs depend on the route).
    pub bound: f64,
    /// The weight `ε` of the iteration that found it.
    pub weight: f64,
    /// When it was found, since the search started.
    #[cfg_attr(
        feature = "serde",
        serde(rename = "elapsed_seconds", serialize_with = "super::seconds")
    )]
    pub elapsed: Duration,
    /// States expanded by then, over all iterations.
    pub expansions: u64,
}

/// What an anytime search returns.
#[derive(Clone, Debug, PartialEq)]
pub struct AnytimePath<S> {
    /// The best path found, with the work of the whole search.
    pub path: Path<S>,
    /// Every solution, in the order found: costs fall, bounds do not rise.
    pub solutions: Vec<BoundedSolution>,
    /// Whether the search proved its last path optimal (bound 1). False when a limit stopped
    /// it, and when nothing can be proven (an inadmissible heuristic, a route-dependent metric).
    pub complete: bool,
}

impl<S> AnytimePath<S> {
    /// The bound of the best path: the last solution's.
    pub fn bound(&self) -> f64 {
        self.solutions.last().map_or(f64::INFINITY, |i| i.bound)
    }
}

impl<'a, L, M, H> Ara<'a, L, M, H>
where
    L: Lattice,
    M: Metric<L::State, L::Edge>,
    H: Heuristic<L::State>,
{
    /// A search on `lattice` with edge costs from `metric`, guided by `heuristic`; weights 3, 2.5,
    /// 2, 1.5, 1 unless set.
    pub fn new(lattice: &'a L, metric: M, heuristic: H) -> Self {
        Self {
            lattice,
            metric,
            heuristic,
            initial_weight: 3.0,
            weight_step: 0.5,
            settings: Settings::default(),
        }
    }

    /// The weight `ε₀ ≥ 1` of the first iteration.
    #[must_use]
    pub fn initial_weight(mut self, weight: f64) -> Self {
        self.initial_weight = weight;
        self
    }

    /// How much `ε` falls from one iteration to the next (> 0); it stops at 1.
    #[must_use]
    pub fn weight_step(mut self, step: f64) -> Self {
        self.weight_step = step;
        self
    }

    settings_builder!();

    /// The metric, with whatever it has recorded.
    pub fn metric(&self) -> &M {
        &self.metric
    }

    /// Finds paths from `start` to a state that satisfies `goal`, better and better.
    ///
    /// # Arguments
    ///
    /// * `start`: where the paths begin; it must be in the lattice.
    /// * `goal`: a [`GoalState`](super::GoalState) or any `FnMut(&State) -> bool`, asked of every
    ///   state reached. The heuristic should estimate the cost to it.
    ///
    /// # Returns
    ///
    /// The best path, every solution with its bound, and whether the last is proven optimal.
    /// A limit hit after the first path ends the search with `complete: false`.
    ///
    /// # Errors
    ///
    /// [`SearchError::NoPath`] when no goal is reachable, the limit errors when a limit comes
    /// before the first path, [`SearchError::InvalidWeight`] for `ε₀` not finite and ≥ 1,
    /// [`SearchError::InvalidWeightStep`], and the errors of [`AStar`](super::AStar).
    pub fn search(
        &mut self,
        start: &L::State,
        goal: impl Goal<L::State>,
    ) -> Result<AnytimePath<L::State>, SearchError<L::State>> {
        self.search_with(start, goal, None)
    }

    /// [`search`](Self::search), keeping the per-state records in `space` for the next search.
    ///
    /// # Errors
    ///
    /// As [`search`](Self::search).
    pub fn search_in(
        &mut self,
        space: &mut SearchSpace,
        start: &L::State,
        goal: impl Goal<L::State>,
    ) -> Result<AnytimePath<L::State>, SearchError<L::State>> {
        self.search_with(start, goal, Some(space))
    }

    fn search_with(
        &mut self,
        start: &L::State,
        goal: impl Goal<L::State>,
        space: Option<&mut SearchSpace>,
    ) -> Result<AnytimePath<L::State>, SearchError<L::State>> {
        if !(self.initial_weight.is_finite() && self.initial_weight >= 1.0) {
            return Err(SearchError::InvalidWeight {
                weight: self.initial_weight,
            });
        }
        if !(self.weight_step.is_finite() && self.weight_step > 0.0) {
            return Err(SearchError::InvalidWeightStep {
                step: self.weight_step,
            });
        }
        let before = self.metric.stats();
        let mut solutions = Vec::new();
        let mut complete = false;
        let admissibility = self.heuristic.admissibility();
        // Costs that depend on the route have no optimum to bound against.
        let fixed_costs = !self.metric.route_dependent();
        let run = Run {
            lattice: self.lattice,
            metric: &mut self.metric,
            heuristic: &mut self.heuristic,
            consistent: fixed_costs && admissibility.is_consistent(),
            admissible: fixed_costs && admissibility.is_admissible(),
            weight: self.initial_weight,
            step: self.weight_step,
            goal,
            start,
            limits: self.settings.limits,
            solutions: &mut solutions,
            complete: &mut complete,
        };
        let result = dispatch(self.lattice, start, self.settings, run, space);
        record_metric(result, self.metric.stats().since(&before)).map(|path| AnytimePath {
            path,
            solutions,
            complete,
        })
    }
}

/// What ARA\* keeps per state.
#[derive(Clone, Copy)]
struct Node {
    /// The cheapest cost from the start found so far.
    g: f64,
    /// The heuristic's value, NaN until computed.
    h: f64,
    /// The cost of the edge from the parent, so that a path's cost is the sum of its edges.
    step: f64,
    parent: Slot,
    /// The iteration (from 1) that last expanded the state; 0 for none.
    closed_in: u32,
    /// Where the state is: on the queue, on INCONS, or neither.
    list: List,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum List {
    None,
    Open,
    Incons,
}

/// One call of [`Ara::search`].
struct Run<'r, L: Lattice, M, H, G> {
    lattice: &'r L,
    metric: &'r mut M,
    heuristic: &'r mut H,
    consistent: bool,
    admissible: bool,
    /// The current iteration's `ε`.
    weight: f64,
    step: f64,
    goal: G,
    start: &'r L::State,
    limits: Limits,
    solutions: &'r mut Vec<BoundedSolution>,
    complete: &'r mut bool,
}

impl<L, M, H, G> Run<'_, L, M, H, G>
where
    L: Lattice,
    M: Metric<L::State, L::Edge>,
    H: Heuristic<L::State>,
    G: Goal<L::State>,
{
    #[inline]
    fn key(&self, g: f64, h: f64) -> Key {
        f_key(g + self.weight * h, g)
    }

    /// One iteration: expands until the best goal's `f` is no larger than the queue's smallest.
    /// `open` lists the slots put on the queue (some since taken off).
    #[expect(
        clippy::too_many_arguments,
        reason = "the loop's state, kept apart from `self`"
    )]
    fn improve<St: Store<L, Node>, Q: Frontier<Key>>(
        &mut self,
        store: &mut St,
        queue: &mut Q,
        iteration: u32,
        best_goal: &mut Option<Slot>,
        open: &mut Vec<Slot>,
        incons: &mut Vec<Slot>,
        stats: &mut Stats,
        budget: &Budget,
    ) -> Result<(), SearchError<L::State>> {
        let lattice = self.lattice;
        let route_dependent = self.metric.route_dependent();
        let final_consistent = self.consistent && self.weight <= 1.0;
        let mut successors = Vec::new();
        let mut reached = Vec::new();
        while let Some((slot, key)) = queue.pop(|_| false, &mut stats.stale_pops) {
            let node = *store.record(slot);
            if node.list != List::Open || key != self.key(node.g, node.h) {
                stats.stale_pops += 1;
                continue;
            }
            if let Some(goal) = *best_goal {
                let goal = *store.record(goal);
                if key_of(node.g + self.weight * node.h) >= key_of(goal.g + self.weight * goal.h) {
                    // Not worth expanding in this iteration: keep it for the next.
                    queue.push(slot, key);
                    return Ok(());
                }
            }
            budget.check(stats)?;
            let state = store.state(lattice, slot)?;
            if route_dependent {
                settle(self.metric, &*store, lattice, &state, node.parent)?;
            }
            stats.expansions += 1;
            let record = store.record(slot);
            record.list = List::None;
            record.closed_in = iteration;

            successors.clear();
            lattice.successors(&state, &mut successors);
            stats.generated += successors.len() as u64;
            store.open_successors(lattice, &state, &successors, false, &mut reached)?;
            for &(next_slot, position) in &reached {
                let (next, edge) = &successors[position as usize];
                let next_node = *store.record(next_slot);
                if final_consistent && next_node.closed_in == iteration {
                    // As in A*: under a consistent heuristic at ε = 1 no edge can improve a
                    // state expanded in this iteration, so the edge is not evaluated.
                    continue;
                }
                let Some(cost) = evaluate(self.metric, (&state, next, *edge), stats, budget)?
                else {
                    continue;
                };
                let g = extended(node.g, cost, (&state, next), stats, budget)?;
                if g >= next_node.g {
                    continue;
                }
                let h = if next_node.h.is_nan() {
                    estimate(self.heuristic, next, stats, budget)?
                } else {
                    next_node.h
                };
                let record = store.record(next_slot);
                record.h = h;
                if h == f64::INFINITY {
                    // No goal beyond this state: never queue it.
                    continue;
                }
                record.g = g;
                record.step = cost;
                record.parent = slot;
                if next_node.closed_in == iteration {
                    if record.list != List::Incons {
                        record.list = List::Incons;
                        incons.push(next_slot);
                    }
                } else {
                    if record.list != List::Open {
                        record.list = List::Open;
                        open.push(next_slot);
                    }
                    queue.push(next_slot, self.key(g, h));
                    stats.heap_pushes += 1;
                }
                if self.goal.is_goal(next) && best_goal.is_none_or(|b| g < store.record(b).g) {
                    *best_goal = Some(next_slot);
                }
            }
        }
        Ok(())
    }

    /// The proven bound on `cost / optimum` for a path of cost at most `cost`: `cost` over the
    /// smallest `g + h` on the queue and INCONS, capped at `ε` for a consistent heuristic once an
    /// iteration has `finished`; 1 when nothing is left to improve.
    fn bound<St: Store<L, Node>>(
        &self,
        store: &mut St,
        cost: f64,
        lists: [&[Slot]; 2],
        finished: bool,
    ) -> f64 {
        if !self.admissible {
            return f64::INFINITY;
        }
        let mut lowest = f64::INFINITY;
        for &slot in lists.iter().copied().flatten() {
            let node = store.record(slot);
            if node.list != List::None {
                lowest = lowest.min(node.g + node.h);
            }
        }
        let ratio = if lowest >= cost { 1.0 } else { cost / lowest };
        if self.consistent && finished {
            ratio.min(self.weight)
        } else {
            ratio
        }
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
        step: 0.0,
        parent: NO_PARENT,
        closed_in: 0,
        list: List::None,
    };

    fn monotone(&self) -> bool {
        // Keys fall when ε does.
        false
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
        let budget = Budget::start(self.limits, self.metric.min_cost())?;
        let mut stats = Stats::default();
        let start =
            store
                .slot(self.lattice, self.start)
                .ok_or_else(|| SearchError::StartNotInLattice {
                    start: self.start.clone(),
                })?;
        let h = estimate(&mut self.heuristic, self.start, &mut stats, &budget)?;
        *store.record(start) = Node {
            g: 0.0,
            h,
            list: List::Open,
            ..Self::UNSEEN
        };
        let mut best_goal = self.goal.is_goal(self.start).then_some(start);
        let (mut open, mut incons) = (vec![start], Vec::new());
        if h < f64::INFINITY {
            queue.push(start, self.key(0.0, h));
            stats.heap_pushes += 1;
        }
        // The cheapest path reported so far: a later iteration can re-parent the goal onto a
        // dearer path with a smaller `g` (an ancestor made cheaper sits on INCONS, its
        // descendants not yet updated), and the best one must not be lost.
        let mut best: Option<(Vec<L::State>, f64)> = None;
        let mut iteration = 1;
        loop {
            let improved = self.improve(
                &mut store,
                &mut queue,
                iteration,
                &mut best_goal,
                &mut open,
                &mut incons,
                &mut stats,
                &budget,
            );
            let Some(goal) = best_goal else {
                improved?;
                budget.stop(&mut stats);
                return Err(SearchError::NoPath { stats });
            };
            let stopped = match improved {
                Ok(()) => None,
                Err(
                    limit @ (SearchError::ExpansionLimit { .. } | SearchError::TimeLimit { .. }),
                ) => limit.stats().copied(),
                Err(error) => return Err(error),
            };
            let cost = chain_cost(&mut store, goal);
            // Against the goal's `g`, the sum the queue's `g + h` are made of: equal costs
            // then give a bound of exactly 1.
            let reached = store.record(goal).g;
            let bound = self.bound(&mut store, reached, [&open, &incons], stopped.is_none());
            let last_bound = self.solutions.last().map_or(f64::INFINITY, |i| i.bound);
            let best_cost = best.as_ref().map_or(f64::INFINITY, |(_, cost)| *cost);
            if cost < best_cost {
                let states =
                    store.trace(self.lattice, goal, |store, slot| store.record(slot).parent)?;
                best = Some((states, cost));
            }
            if cost < best_cost || bound < last_bound {
                budget.stop(&mut stats);
                // The bound holds for the best path too: it costs no more than the goal's `g`.
                self.solutions.push(BoundedSolution {
                    cost: cost.min(best_cost),
                    bound: bound.min(last_bound),
                    weight: self.weight,
                    elapsed: stats.elapsed,
                    expansions: stats.expansions,
                });
            }
            let finished = bound <= 1.0 || (self.weight <= 1.0 && incons.is_empty());
            if stopped.is_some() || finished {
                *self.complete = stopped.is_none() && bound <= 1.0;
                let mut stats = stopped.unwrap_or(stats);
                budget.stop(&mut stats);
                let (states, cost) = best.unwrap_or_default();
                return Ok(Path {
                    states,
                    cost,
                    stats,
                });
            }
            // The next iteration: a lower ε, INCONS moved to the queue, every queued state
            // re-keyed, nothing expanded yet.
            self.weight = (self.weight - self.step).max(1.0);
            iteration += 1;
            for &slot in &incons {
                let record = store.record(slot);
                if record.list == List::Incons {
                    record.list = List::Open;
                    open.push(slot);
                }
            }
            incons.clear();
            open.retain(|&slot| store.record(slot).list == List::Open);
            open.sort_unstable();
            open.dedup();
            for &slot in &open {
                let node = *store.record(slot);
                queue.push(slot, self.key(node.g, node.h));
                stats.heap_pushes += 1;
            }
        }
    }
}

/// The cost of the path to `goal` in the search tree, the sum of its edges from the start (the
/// order in which `g` adds them): a state's `g` can be older than its parent's, and larger than
/// its path's cost.
fn chain_cost<L: Lattice, St: Store<L, Node>>(store: &mut St, goal: Slot) -> f64 {
    let mut steps = Vec::new();
    let mut slot = goal;
    loop {
        let node = *store.record(slot);
        if node.parent == NO_PARENT {
            return steps.iter().rev().sum();
        }
        steps.push(node.step);
        slot = node.parent;
    }
}
