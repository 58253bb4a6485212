//! Bidirectional Dijkstra and bidirectional A\* (NBA\*).

use super::queue::{FKey as Key, Frontier, LazyHeap, Reusable, f_key};
use super::run::{
    Budget, DENSE_LIMIT, Settings, estimate, evaluate, extended, limits_builder, record_metric,
};
use super::store::{DenseStore, HashStore, NO_PARENT, PagedStore, Slot, Store};
use super::{
    Heuristic, Lattice, Limits, Metric, Path, Predecessors, SearchError, SearchSpace, Stats, Zero,
};

/// A cheapest path found by two searches at once, one from the start and one back from the
/// goal: Dijkstra's algorithm from both ends, or A\* from both ends in the form of NBA\*.
///
/// The lattice must list the edges into a state ([`Predecessors`]); a lattice that cannot does
/// not compile here. Each step expands a state on the side with fewer queued states.
///
/// * **Bidirectional Dijkstra** ([`dijkstra`](Self::dijkstra)) stops when the two queues'
///   smallest costs add up to at least the cheapest path through a state reached from both ends.
/// * **NBA\*** ([`new`](Self::new); Pijls and Post 2009) guides each side by its own heuristic:
///   to the goal forward, to the start backward. Both must be
///   [consistent](super::Admissibility::Consistent). A state expanded by either side is closed
///   to both. A state `x` taken off one side is *rejected* (closed without being expanded) when
///   `f(x) ≥ L`, or `g(x) + F − h'(x) ≥ L`, where `L` is the cheapest path met so far, `F` the
///   other side's smallest `f` and `h'` the other side's heuristic. The search stops when one
///   side's smallest `f` reaches `L`. With zero heuristics it is bidirectional Dijkstra.
///
/// Every state is priced at most once per side; nothing is re-opened. The cost returned is the
/// two sides' costs of the state where they met, added: it can differ from the left-to-right sum
/// of the path's edges in the last bits.
///
/// # Complexity
///
/// `O((V + E) log V)` time for the `V` states and `E` edges the two sides reach; a record of 40
/// bytes per state reached. On an open grid with an exact heuristic it expands no fewer states
/// than A\*; where the heuristic is weak (costs that vary, obstacles) the two searches meet
/// early and each covers about half the area (measured in `docs/results/variants.md`).
///
/// # Example
///
/// ```
/// use covplan::lattice::{Grid, GridDistance, Neighbourhood};
/// use covplan::search::{AStar, Bidirectional, GoalState};
///
/// let grid = Grid::new([60, 60], Neighbourhood::Full)?.with_hashed_multipliers(7, 1.0..2.0)?;
/// let (start, goal) = (grid.cell([0, 0]).unwrap(), grid.cell([59, 30]).unwrap());
/// let both = Bidirectional::new(
///     &grid,
///     grid.metric(),
///     GridDistance::new(&grid, goal),
///     GridDistance::new(&grid, start),
/// )
/// .search(&start, &goal)?;
/// let one = AStar::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
///     .search(&start, GoalState(goal))?;
/// assert!((both.cost - one.cost).abs() <= 1e-9 * one.cost);
/// assert_eq!(both.states.first(), Some(&start));
/// assert_eq!(both.states.last(), Some(&goal));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// References: I. Pohl, "Bi-directional search", *Machine Intelligence* 6, 1971 (the
/// cardinality rule for choosing a side); W. Pijls, H. Post, "Yet another bidirectional
/// algorithm for shortest paths", Econometric Institute Report EI 2009-10, Erasmus University
/// Rotterdam, 2009 (NBA\*).
#[derive(Debug)]
pub struct Bidirectional<'a, L, M, HF, HB> {
    lattice: &'a L,
    metric: M,
    to_goal: HF,
    to_start: HB,
    /// Built by [`dijkstra`](Self::dijkstra): both heuristics are zero, which allows the
    /// earlier stop.
    zero_heuristics: bool,
    settings: Settings,
}

impl<'a, L, M> Bidirectional<'a, L, M, Zero, Zero>
where
    L: Predecessors,
    M: Metric<L::State, L::Edge>,
{
    /// Bidirectional Dijkstra on `lattice` with edge costs from `metric`.
    pub fn dijkstra(lattice: &'a L, metric: M) -> Self {
        Self {
            zero_heuristics: true,
            ..Self::new(lattice, metric, Zero, Zero)
        }
    }
}

impl<'a, L, M, HF, HB> Bidirectional<'a, L, M, HF, HB>
where
    L: Predecessors,
    M: Metric<L::State, L::Edge>,
    HF: Heuristic<L::State>,
    HB: Heuristic<L::State>,
{
    /// NBA\* on `lattice` with edge costs from `metric`, guided forward by `to_goal` (an
    /// estimate of the cost from a state to the goal) and backward by `to_start` (of the cost
    /// from the start to a state). Both must be consistent.
    pub fn new(lattice: &'a L, metric: M, to_goal: HF, to_start: HB) -> Self {
        Self {
            lattice,
            metric,
            to_goal,
            to_start,
            zero_heuristics: false,
            settings: Settings::default(),
        }
    }

    limits_builder!();

    /// The metric, with whatever it has recorded.
    pub fn metric(&self) -> &M {
        &self.metric
    }

    /// Finds a cheapest path from `start` to `goal`.
    ///
    /// # Arguments
    ///
    /// * `start`, `goal`: the two ends; both must be in the lattice. The goal is one state, not a
    ///   predicate: the backward search starts there.
    ///
    /// # Returns
    ///
    /// The path (both ends included), its cost and the statistics of both sides together.
    ///
    /// # Errors
    ///
    /// [`SearchError::NoPath`], the limit errors, [`SearchError::InvalidCost`] and
    /// [`SearchError::InvalidHeuristic`] for NaN or negative values,
    /// [`SearchError::HeuristicNotConsistent`] for a heuristic not declared consistent,
    /// [`SearchError::RouteDependentMetric`], and the input errors
    /// ([`SearchError::StartNotInLattice`], [`SearchError::GoalNotInLattice`], ...).
    pub fn search(
        &mut self,
        start: &L::State,
        goal: &L::State,
    ) -> Result<Path<L::State>, SearchError<L::State>> {
        self.search_with(start, goal, None)
    }

    /// [`search`](Self::search), keeping the per-state records in `space` for the next search:
    /// a query then costs what it touches, not the lattice's size.
    ///
    /// # Errors
    ///
    /// As [`search`](Self::search).
    pub fn search_in(
        &mut self,
        space: &mut SearchSpace,
        start: &L::State,
        goal: &L::State,
    ) -> Result<Path<L::State>, SearchError<L::State>> {
        self.search_with(start, goal, Some(space))
    }

    fn search_with(
        &mut self,
        start: &L::State,
        goal: &L::State,
        space: Option<&mut SearchSpace>,
    ) -> Result<Path<L::State>, SearchError<L::State>> {
        self.settings.limits.validate()?;
        for (which, declared) in [
            ("forward", self.to_goal.admissibility()),
            ("backward", self.to_start.admissibility()),
        ] {
            if !declared.is_consistent() {
                return Err(SearchError::HeuristicNotConsistent {
                    search: "bidirectional A* (NBA*)",
                    which,
                    declared,
                });
            }
        }
        if self.metric.route_dependent() {
            return Err(SearchError::RouteDependentMetric);
        }
        let lattice = self.lattice;
        if !lattice.contains(start) {
            return Err(SearchError::StartNotInLattice {
                start: start.clone(),
            });
        }
        if !lattice.contains(goal) {
            return Err(SearchError::GoalNotInLattice { goal: goal.clone() });
        }
        let before = self.metric.stats();
        let run = Run {
            lattice,
            metric: &mut self.metric,
            to_goal: &mut self.to_goal,
            to_start: &mut self.to_start,
            start,
            goal,
            zero_heuristics: self.zero_heuristics,
            limits: self.settings.limits,
        };
        let result = match (lattice.index_count(), space) {
            (Some(_), Some(space)) => {
                let (store, fronts) = space.parts(lattice, UNSEEN, Fronts::default)?;
                run.run(store, fronts)
            }
            (Some(count), None) if count <= DENSE_LIMIT => {
                run.run(DenseStore::new(lattice, UNSEEN)?, &mut Fronts::default())
            }
            (Some(_), None) => run.run(
                &mut PagedStore::new(lattice, UNSEEN)?,
                &mut Fronts::default(),
            ),
            (None, _) => run.run(HashStore::new(UNSEEN), &mut Fronts::default()),
        };
        record_metric(result, self.metric.stats().since(&before))
    }
}

/// The two sides: 0 searches forward from the start, 1 backward from the goal.
const FORWARD: usize = 0;

/// What the search keeps per state, for each side.
#[derive(Clone, Copy)]
struct Node {
    g: [f64; 2],
    /// The side's heuristic, NaN until computed.
    h: [f64; 2],
    parent: [Slot; 2],
}

const UNSEEN: Node = Node {
    g: [f64::INFINITY; 2],
    h: [f64::NAN; 2],
    parent: [NO_PARENT; 2],
};

/// The queues of the two sides.
struct Fronts([LazyHeap<Key>; 2]);

impl Default for Fronts {
    fn default() -> Self {
        Self([LazyHeap::new(), LazyHeap::new()])
    }
}

impl Reusable for Fronts {
    fn clear(&mut self) {
        self.0.iter_mut().for_each(Reusable::clear);
    }
}

/// One call of [`Bidirectional::search`].
struct Run<'r, L: Lattice, M, HF, HB> {
    lattice: &'r L,
    metric: &'r mut M,
    to_goal: &'r mut HF,
    to_start: &'r mut HB,
    start: &'r L::State,
    goal: &'r L::State,
    zero_heuristics: bool,
    limits: Limits,
}

impl<L, M, HF, HB> Run<'_, L, M, HF, HB>
where
    L: Predecessors,
    M: Metric<L::State, L::Edge>,
    HF: Heuristic<L::State>,
    HB: Heuristic<L::State>,
{
    /// The heuristic of `side` at `state`.
    fn estimate(
        &mut self,
        side: usize,
        state: &L::State,
        stats: &mut Stats,
        budget: &Budget,
    ) -> Result<f64, SearchError<L::State>> {
        if side == FORWARD {
            estimate(&mut self.to_goal, state, stats, budget)
        } else {
            estimate(&mut self.to_start, state, stats, budget)
        }
    }

    /// Puts each end on its side's queue; returns their slots.
    fn seed<St: Store<L, Node>>(
        &mut self,
        store: &mut St,
        fronts: &mut Fronts,
        stats: &mut Stats,
        budget: &Budget,
    ) -> Result<[Slot; 2], SearchError<L::State>> {
        let ends = [self.start, self.goal];
        let mut slots = [NO_PARENT; 2];
        for (side, end) in ends.into_iter().enumerate() {
            // Both ends are in the lattice (checked before); only a full hash store refuses.
            let slot = store
                .slot(self.lattice, end)
                .ok_or(SearchError::LatticeTooLarge {
                    count: NO_PARENT as usize,
                })?;
            let h = self.estimate(side, end, stats, budget)?;
            let record = store.record(slot);
            record.g[side] = 0.0;
            record.h[side] = h;
            if h < f64::INFINITY {
                fronts.0[side].push(slot, f_key(h, 0.0));
                stats.heap_pushes += 1;
            }
            slots[side] = slot;
        }
        Ok(slots)
    }

    fn run<St: Store<L, Node>>(
        mut self,
        mut store: St,
        fronts: &mut Fronts,
    ) -> Result<Path<L::State>, SearchError<L::State>> {
        let lattice = self.lattice;
        let budget = Budget::start(self.limits, self.metric.min_cost())?;
        let mut stats = Stats::default();
        let (mut neighbours, mut open) = (Vec::new(), Vec::new());
        let slots = self.seed(&mut store, fronts, &mut stats, &budget)?;
        // The cheapest path met so far (`L`), and the state where the two sides met on it.
        let (mut best, mut meet) = if slots[0] == slots[1] {
            (0.0, slots[0])
        } else {
            (f64::INFINITY, NO_PARENT)
        };

        loop {
            let smallest = smallest_f(&mut store, fronts, &mut stats);
            if smallest[0] >= best
                || smallest[1] >= best
                || (self.zero_heuristics && smallest[0] + smallest[1] >= best)
            {
                break;
            }
            let side = usize::from(fronts.0[1].len() < fronts.0[0].len());
            let other = 1 - side;
            let Some((slot, _)) = fronts.0[side].pop(|_| false, &mut 0) else {
                break;
            };
            store.expanded().set(slot, true);
            let node = *store.record(slot);
            let state = store.state(lattice, slot)?;
            let g = node.g[side];
            let h_other = if node.h[other].is_nan() {
                let h = self.estimate(other, &state, &mut stats, &budget)?;
                store.record(slot).h[other] = h;
                h
            } else {
                node.h[other]
            };
            // Rejected: no path through this state beats `best`.
            if g + node.h[side] >= best || g + smallest[other] - h_other >= best {
                continue;
            }
            budget.check(&mut stats)?;
            stats.expansions += 1;

            neighbours.clear();
            if side == FORWARD {
                lattice.successors(&state, &mut neighbours);
            } else {
                lattice.predecessors(&state, &mut neighbours);
            }
            stats.generated += neighbours.len() as u64;
            store.open_successors(lattice, &state, &neighbours, true, &mut open)?;
            for &(next_slot, position) in &open {
                let (next, edge) = &neighbours[position as usize];
                let ends = if side == FORWARD {
                    (&state, next, *edge)
                } else {
                    (next, &state, *edge)
                };
                let Some(cost) = evaluate(&mut self.metric, ends, &mut stats, &budget)? else {
                    continue;
                };
                let next_g = extended(g, cost, (ends.0, ends.1), &mut stats, &budget)?;
                let record = *store.record(next_slot);
                if next_g >= record.g[side] {
                    continue;
                }
                let h = if record.h[side].is_nan() {
                    self.estimate(side, next, &mut stats, &budget)?
                } else {
                    record.h[side]
                };
                let record = store.record(next_slot);
                record.h[side] = h;
                if h == f64::INFINITY {
                    continue;
                }
                record.g[side] = next_g;
                record.parent[side] = slot;
                let through = next_g + record.g[other];
                fronts.0[side].push(next_slot, f_key(next_g + h, next_g));
                stats.heap_pushes += 1;
                if through < best {
                    best = through;
                    meet = next_slot;
                }
            }
        }
        budget.stop(&mut stats);
        if meet == NO_PARENT {
            return Err(SearchError::NoPath { stats });
        }
        let states = join(&mut store, lattice, meet)?;
        Ok(Path {
            states,
            cost: best,
            stats,
        })
    }
}

/// Each side's smallest `f` (infinite for an empty side), after dropping the stale entries on
/// top of its queue.
fn smallest_f<L: Lattice, St: Store<L, Node>>(
    store: &mut St,
    fronts: &mut Fronts,
    stats: &mut Stats,
) -> [f64; 2] {
    let mut smallest = [f64::INFINITY; 2];
    for (side, (front, smallest)) in fronts.0.iter_mut().zip(&mut smallest).enumerate() {
        while let Some((slot, key)) = front.peek() {
            let node = *store.record(slot);
            let f = node.g[side] + node.h[side];
            if !store.expanded().contains(slot) && key == f_key(f, node.g[side]) {
                *smallest = f;
                break;
            }
            front.pop(|_| false, &mut 0);
            stats.stale_pops += 1;
        }
    }
    smallest
}

/// The path through `meet`: from the start along the forward parents, on to the goal along the
/// backward ones.
fn join<L: Lattice, St: Store<L, Node>>(
    store: &mut St,
    lattice: &L,
    meet: Slot,
) -> Result<Vec<L::State>, SearchError<L::State>> {
    let mut states = store.trace(lattice, meet, |store, slot| store.record(slot).parent[0])?;
    let mut slot = store.record(meet).parent[1];
    while slot != NO_PARENT {
        states.push(store.state(lattice, slot)?);
        slot = store.record(slot).parent[1];
    }
    Ok(states)
}
