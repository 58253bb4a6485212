//! Lazy Receding-Horizon A\* (LRA\*), with Lazy Weighted A\* (lookahead 1) and LazySP with the
//! forward selector (infinite lookahead) as its extremes.
//!
//! This file holds the search's records and its main loop; the rest is by concern:
//! `expand.rs` grows the tree within the lookahead and evaluates the best path, `repair.rs`
//! mends the tree after an evaluation, `tree.rs` keeps the tree's links and queues, and
//! `invariants.rs` checks the tree in debug builds.

mod expand;
mod invariants;
mod repair;
mod tree;

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use super::queue::Frontier;
use super::run::{BestFirst, Budget, Settings, dispatch, estimate, limits_builder, record_metric};
use super::store::{NO_PARENT, Slot, Store};
use super::{Goal, Heuristic, Lattice, Limits, Metric, Path, SearchError, SearchSpace, Stats};

/// Lazy Receding-Horizon A\*: A\* for graphs whose edges are expensive to evaluate, which
/// searches on the metric's cheap [estimates](Metric::estimate) and evaluates the true
/// [cost](Metric::cost) of an edge only when a path through it looks best.
///
/// The search grows a tree best-first by `f = g + h`, where `g` adds true costs on evaluated
/// edges and estimates on the others, but lets no path carry more than `α` (the *lookahead*)
/// unevaluated edges. When a vertex with `α` unevaluated edges on its path (or a goal) is the best
/// on the frontier, the first unevaluated edge of its path is evaluated (the whole path for a
/// goal): the *forward selector*. `α = 1` is Lazy Weighted A\*; `α = ∞`
/// ([`INFINITE_LOOKAHEAD`]) is LazySP, which evaluates only edges of the lazy shortest
/// path. In between, larger `α` trades edge evaluations for tree upkeep.
///
/// # Edges costlier than their estimate
///
/// The reference code knows two outcomes, "free at its estimate" and "blocked". Here an edge may
/// also cost more than its estimate (the usual case for a metric whose estimate is a bound): the subtree below it is
/// cut from the tree and repaired, the evaluated edge a candidate parent edge at its true cost;
/// evaluation of the rest of that path stops; and the
/// search ends only when a goal's path is fully evaluated and its cost is no larger than every
/// queue key. So the result is optimal whenever the estimates never exceed the costs and the
/// heuristic is admissible; with estimates at most `ε` times the costs it costs at most `ε`
/// times the optimum.
///
/// Each edge is evaluated at most once: the search keeps every evaluated cost and reports cache
/// hits in [`LazyStats`](super::LazyStats). Edges are identified by their source and their
/// position in the source's successor list, so the lattice must list a state's successors in the
/// same order every time (all of this crate's do).
///
/// The repair keeps the search's work: the cut vertices are re-attached in order of their new
/// cost, as a Dijkstra search within the cut, each to its cheapest expanded parent. Below an edge
/// that costs more than its estimate (or is blocked) costs only rise, so a vertex that was
/// expanded stays expanded, its successors hanging from it again, unless its path now carries
/// the whole lookahead. Where costs fall (an edge cheaper than its estimate, or a cheaper path to
/// a tree vertex) the cut vertices are expanded again, to pass the lower costs on.
///
/// # Ties
///
/// Queues order by `f`, then by slot (the dense index, or the order of discovery); a vertex keeps
/// its parent on an equal cost. Identical inputs give identical evaluation sequences.
///
/// # Complexity
///
/// Each evaluation costs tree upkeep of `O(E log E)` in the edges `E` into and out of the subtree
/// it changes; with `α = ∞` a blocked edge near the start can cut most of the tree. Space: a
/// record per state reached and a record per edge generated.
///
/// # Example
///
/// ```
/// use covplan::lattice::{Grid, GridDistance, Neighbourhood};
/// use covplan::search::{AStar, GoalState, INFINITE_LOOKAHEAD, LraStar};
///
/// let grid = Grid::new([20, 20], Neighbourhood::Full)?.with_hashed_multipliers(7, 1.0..3.0)?;
/// let (start, goal) = (grid.cell([0, 0]).unwrap(), grid.cell([19, 15]).unwrap());
/// let h = GridDistance::new(&grid, goal);
/// let astar = AStar::new(&grid, grid.metric(), h).search(&start, GoalState(goal))?;
/// for lookahead in [1, 4, INFINITE_LOOKAHEAD] {
///     let lazy = LraStar::new(&grid, grid.metric(), h).lookahead(lookahead).search(&start, GoalState(goal))?;
///     assert!((lazy.cost - astar.cost).abs() < 1e-9);
///     assert!(lazy.stats.edge_evaluations < astar.stats.edge_evaluations);
/// }
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// References: A. Mandalika, O. Salzman, S. Srinivasa, "Lazy Receding Horizon A\* for Efficient
/// Path Planning in Graphs with Expensive-to-Evaluate Edges", *ICAPS* 2018; C. M. Dellin,
/// S. S. Srinivasa, "A Unifying Formalism for Shortest Path Problems with Expensive Edge
/// Evaluations via Lazy Best-First Search over Paths with Edge Selectors", *ICAPS* 2016.
#[derive(Debug)]
pub struct LraStar<'a, L, M, H> {
    lattice: &'a L,
    metric: M,
    heuristic: H,
    lookahead: u32,
    settings: Settings,
}

/// The infinite lookahead of [`LraStar`]: LazySP with the forward selector.
pub const INFINITE_LOOKAHEAD: u32 = u32::MAX;

impl<'a, L, M, H> LraStar<'a, L, M, H>
where
    L: Lattice,
    M: Metric<L::State, L::Edge>,
    H: Heuristic<L::State>,
{
    /// A search with lookahead 1 (Lazy Weighted A\*) on `lattice`, with estimates and costs from
    /// `metric` and the heuristic `heuristic`.
    pub fn new(lattice: &'a L, metric: M, heuristic: H) -> Self {
        Self {
            lattice,
            metric,
            heuristic,
            lookahead: 1,
            settings: Settings::default(),
        }
    }

    /// Sets the lookahead `α ≥ 1`: at most `α` unevaluated edges on any path of the tree;
    /// [`INFINITE_LOOKAHEAD`] for LazySP.
    #[must_use]
    pub fn lookahead(mut self, lookahead: u32) -> Self {
        self.lookahead = lookahead;
        self
    }

    limits_builder!();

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
    /// The path, its cost (a sum of true costs, every edge on it evaluated) and the statistics,
    /// with the lazy search's own counters in [`Stats::lazy`](super::Stats::lazy).
    ///
    /// # Errors
    ///
    /// [`SearchError::InvalidLookahead`] for a lookahead of 0,
    /// [`SearchError::RouteDependentMetric`] for a metric whose costs depend on the route,
    /// [`SearchError::SuccessorsChanged`] for a lattice that lists a state's successors
    /// in another number or order when it is expanded again, [`SearchError::NoPath`], the
    /// limit errors, [`SearchError::InvalidCost`], [`SearchError::InvalidEstimate`],
    /// [`SearchError::InvalidHeuristic`], and the input errors.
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
        if self.lookahead == 0 {
            return Err(SearchError::InvalidLookahead);
        }
        if self.metric.route_dependent() {
            return Err(SearchError::RouteDependentMetric);
        }
        let before = self.metric.stats();
        let run = Run {
            lattice: self.lattice,
            metric: &mut self.metric,
            heuristic: &mut self.heuristic,
            goal,
            start,
            limits: self.settings.limits,
            alpha: self.lookahead,
        };
        let result = dispatch(self.lattice, start, self.settings, run, space);
        record_metric(result, self.metric.stats().since(&before))
    }
}

/// A slot that is none.
const NONE: Slot = NO_PARENT;

/// Where a vertex is queued.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Queue {
    None,
    Extend,
    Frontier,
}

/// What LRA\* keeps per state.
#[derive(Clone, Copy, Debug)]
struct Vertex {
    /// Cost from the start along the tree: true costs on evaluated edges, estimates elsewhere.
    g: f64,
    /// The heuristic's value, NaN until computed.
    h: f64,
    parent: Slot,
    /// The record of the edge from the parent.
    parent_edge: u32,
    /// Unevaluated edges on the tree path from the start.
    budget: u32,
    in_tree: bool,
    expanded: bool,
    goal: bool,
    queue: Queue,
    /// Queue entries carry the version they were pushed at; older ones are stale.
    version: u32,
    first_child: Slot,
    next_sibling: Slot,
    previous_sibling: Slot,
    /// The first edge of the list (through [`Link::next_into`]) of the edges into this vertex
    /// from expanded vertices.
    incoming: u32,
    /// This vertex's out-edges, `first_out..first_out + out_degree` in the edge records;
    /// `NO_EDGE` until its first expansion (a vertex expanded again has the same edges).
    first_out: u32,
    out_degree: u32,
}

/// No edge record.
const NO_EDGE: u32 = u32::MAX;

/// An edge out of an expanded vertex, recorded at its source's first expansion.
#[derive(Clone, Copy, Debug)]
struct EdgeRecord<E> {
    to: Slot,
    edge: E,
    estimate: f64,
    cost: Evaluation,
}

/// Where an edge record sits among the edges into its target: its source and the next edge
/// into the same target. Kept apart from the records, so that the repair's walks along these
/// lists touch 8 bytes an edge.
#[derive(Clone, Copy, Debug)]
struct Link {
    from: Slot,
    next_into: u32,
}

/// What is known of an edge's true cost.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Evaluation {
    Pending,
    Cost(f64),
    Blocked,
}

impl Evaluation {
    /// An edge's record before it is evaluated: pending, or blocked when its estimate is
    /// infinite (known to be blocked; it is never evaluated).
    fn unevaluated(estimate: f64) -> Self {
        if estimate.is_finite() {
            Self::Pending
        } else {
            Self::Blocked
        }
    }
}

impl<E> EdgeRecord<E> {
    /// The weight a path through this edge adds, and whether it is the true cost; `None` if
    /// the edge is blocked.
    fn weight(&self) -> Option<(f64, bool)> {
        match self.cost {
            Evaluation::Cost(cost) => Some((cost, true)),
            Evaluation::Blocked => None,
            Evaluation::Pending => Some((self.estimate, false)),
        }
    }
}

/// A queue of `(f, slot)` with lazy deletion by version.
type Heap = BinaryHeap<Reverse<(u64, Slot, u32)>>;

/// The repair's queue of `(g, vertex)`, each entry valid while `g` is the vertex's tentative cost.
type RepairHeap = BinaryHeap<Reverse<(u64, Slot)>>;

/// One call of [`LraStar::search`].
struct Run<'r, L: Lattice, M, H, G> {
    lattice: &'r L,
    metric: &'r mut M,
    heuristic: &'r mut H,
    goal: G,
    start: &'r L::State,
    limits: Limits,
    alpha: u32,
}

/// The search's mutable state beside the per-vertex records.
struct Lazy<S, E> {
    extend: Heap,
    frontier: Heap,
    /// Every edge out of an expanded vertex, each source's consecutive.
    edges: Vec<EdgeRecord<E>>,
    /// Each edge's [`Link`], by the same index.
    links: Vec<Link>,
    repair: RepairHeap,
    /// An edge `(from, to)` the repair could not offer because the cost through it overflows.
    overflow: Option<(Slot, Slot)>,
    stats: Stats,
    /// Every slot given a record, for the invariant checks (debug builds).
    touched: Vec<Slot>,
    /// Scratch lists, kept so that the search's loop does not allocate: the successors of the
    /// vertex being extended, the vertices below an evaluated edge, and the vertices whose
    /// parent edge is unevaluated on the path being evaluated.
    successors: Vec<(S, E)>,
    below: Vec<Slot>,
    unevaluated: Vec<Slot>,
}

impl<L, M, H, G> BestFirst<L> for Run<'_, L, M, H, G>
where
    L: Lattice,
    M: Metric<L::State, L::Edge>,
    H: Heuristic<L::State>,
    G: Goal<L::State>,
{
    type Record = Vertex;
    type Key = u64;
    const UNSEEN: Vertex = Vertex {
        g: f64::INFINITY,
        h: f64::NAN,
        parent: NONE,
        parent_edge: NO_EDGE,
        budget: 0,
        in_tree: false,
        expanded: false,
        goal: false,
        queue: Queue::None,
        version: 0,
        first_child: NONE,
        next_sibling: NONE,
        previous_sibling: NONE,
        incoming: NO_EDGE,
        first_out: NO_EDGE,
        out_degree: 0,
    };

    fn monotone(&self) -> bool {
        false
    }

    fn run<St, Q>(
        mut self,
        mut store: St,
        _unused: Q,
    ) -> Result<Path<L::State>, SearchError<L::State>>
    where
        St: Store<L, Self::Record>,
        Q: Frontier<u64>,
    {
        let budget = Budget::start(self.limits, self.metric.min_cost())?;
        let mut lazy = Lazy {
            extend: Heap::new(),
            frontier: Heap::new(),
            edges: Vec::new(),
            links: Vec::new(),
            repair: RepairHeap::new(),
            overflow: None,
            stats: Stats::default(),
            touched: Vec::new(),
            successors: Vec::new(),
            below: Vec::new(),
            unevaluated: Vec::new(),
        };
        let start =
            store
                .slot(self.lattice, self.start)
                .ok_or_else(|| SearchError::StartNotInLattice {
                    start: self.start.clone(),
                })?;
        if cfg!(debug_assertions) {
            lazy.touched.push(start);
        }
        if self.goal.is_goal(self.start) {
            budget.stop(&mut lazy.stats);
            return Ok(Path {
                states: vec![self.start.clone()],
                cost: 0.0,
                stats: lazy.stats,
            });
        }
        let h = estimate(&mut self.heuristic, self.start, &mut lazy.stats, &budget)?;
        {
            let vertex = store.record(start);
            vertex.g = 0.0;
            vertex.h = h;
            vertex.in_tree = true;
        }
        if h < f64::INFINITY {
            self.place(&mut store, &mut lazy, start);
        }
        loop {
            self.extend(&mut store, &mut lazy, &budget)?;
            let Some(x) = Self::pop(
                &mut store,
                &mut lazy.frontier,
                Queue::Frontier,
                &mut lazy.stats,
            ) else {
                budget.stop(&mut lazy.stats);
                return Err(SearchError::NoPath { stats: lazy.stats });
            };
            lazy.stats.lazy.frontier_pops += 1;
            let vertex = *store.record(x);
            if vertex.goal && vertex.budget == 0 {
                let states = store.trace(self.lattice, x, |store, v| store.record(v).parent)?;
                budget.stop(&mut lazy.stats);
                return Ok(Path {
                    states,
                    cost: vertex.g,
                    stats: lazy.stats,
                });
            }
            self.evaluate_path(&mut store, &mut lazy, &budget, x)?;
            if let Some((from, to)) = lazy.overflow {
                budget.stop(&mut lazy.stats);
                return Err(SearchError::CostOverflow {
                    from: store.state(self.lattice, from)?,
                    to: store.state(self.lattice, to)?,
                    stats: lazy.stats,
                });
            }
            if cfg!(debug_assertions) {
                self.check_tree(&mut store, &lazy, start);
            }
        }
    }
}
