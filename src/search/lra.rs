//! Lazy Receding-Horizon A\* (LRA\*), with Lazy Weighted A\* (lookahead 1) and LazySP with the
//! forward selector (infinite lookahead) as its extremes.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::time::Instant;

use rustc_hash::FxHashMap;

use super::queue::{Frontier, key_of};
use super::run::{
    BestFirst, Budget, Settings, dispatch, estimate, evaluate, limits_builder, record_metric,
};
use super::store::{NO_PARENT, Slot, Store};
use super::{Goal, Heuristic, Lattice, Limits, Metric, Path, SearchError, Stats};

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
/// also cost more than its estimate (the covariant metric's usual case): the subtree below it is
/// cut from the tree and every cut vertex re-attached to its best parent outside the cut, the
/// evaluated edge a candidate at its true cost; evaluation of the rest of that path stops; and the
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
/// # Ties
///
/// Queues order by `f`, then by slot (the dense index, or the order of discovery); a vertex keeps
/// its parent on an equal cost. Identical inputs give identical evaluation sequences.
///
/// # Complexity
///
/// Each evaluation costs tree upkeep proportional to the subtree it changes; with `α = ∞` a
/// blocked edge near the start can cut most of the tree. Space: a record per state reached, a
/// record per edge generated, and the evaluated costs.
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
    /// [`SearchError::NoPath`], the
    /// limit errors, [`SearchError::InvalidCost`], [`SearchError::InvalidEstimate`],
    /// [`SearchError::InvalidHeuristic`], and the input errors.
    pub fn search(
        &mut self,
        start: &L::State,
        goal: impl Goal<L::State>,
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
        let result = dispatch(self.lattice, start, self.settings, run);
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
#[expect(
    clippy::struct_excessive_bools,
    reason = "independent flags of one vertex"
)]
struct Vertex<E> {
    /// Cost from the start along the tree: true costs on evaluated edges, estimates elsewhere.
    g: f64,
    /// The heuristic's value, NaN until computed.
    h: f64,
    parent: Slot,
    /// The edge from the parent: its value, its position among the parent's successors, the
    /// weight it adds to `g` and whether that weight is its true cost.
    edge: Option<E>,
    edge_index: u32,
    weight: f64,
    evaluated: bool,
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
    /// Head of the list of edges into this vertex from expanded vertices.
    incoming: u32,
    /// Whether this vertex's out-edges are in its successors' incoming lists (once: a vertex
    /// expanded again has the same edges).
    recorded: bool,
}

/// An edge into a vertex, recorded when its source was expanded.
#[derive(Clone, Copy, Debug)]
struct Incoming<E> {
    from: Slot,
    index: u32,
    edge: E,
    estimate: f64,
    next: u32,
}

/// The best parent found for a vertex being re-attached.
struct Candidate<E> {
    g: f64,
    edge: Incoming<E>,
    weight: f64,
    evaluated: bool,
}

/// A queue of `(f, slot)` with lazy deletion by version.
type Heap = BinaryHeap<Reverse<(u64, Slot, u32)>>;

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
struct Lazy<E> {
    extend: Heap,
    frontier: Heap,
    /// Evaluated costs by `(source slot, successor position)`; `None` = blocked.
    costs: FxHashMap<u64, Option<f64>>,
    incoming: Vec<Incoming<E>>,
    stats: Stats,
    /// Every slot given a record, for the invariant checks (debug builds).
    touched: Vec<Slot>,
}

fn edge_key(from: Slot, index: u32) -> u64 {
    (u64::from(from) << 32) | u64::from(index)
}

impl<L, M, H, G> BestFirst<L> for Run<'_, L, M, H, G>
where
    L: Lattice,
    M: Metric<L::State, L::Edge>,
    H: Heuristic<L::State>,
    G: Goal<L::State>,
{
    type Record = Vertex<L::Edge>;
    type Key = u64;
    const UNSEEN: Vertex<L::Edge> = Vertex {
        g: f64::INFINITY,
        h: f64::NAN,
        parent: NONE,
        edge: None,
        edge_index: 0,
        weight: 0.0,
        evaluated: true,
        budget: 0,
        in_tree: false,
        expanded: false,
        goal: false,
        queue: Queue::None,
        version: 0,
        first_child: NONE,
        next_sibling: NONE,
        previous_sibling: NONE,
        incoming: u32::MAX,
        recorded: false,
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
        let budget = Budget::start(self.limits);
        let mut lazy = Lazy {
            extend: Heap::new(),
            frontier: Heap::new(),
            costs: FxHashMap::default(),
            incoming: Vec::new(),
            stats: Stats::default(),
            touched: Vec::new(),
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
                let states = store.trace(self.lattice, x, |v| v.parent)?;
                budget.stop(&mut lazy.stats);
                return Ok(Path {
                    states,
                    cost: vertex.g,
                    stats: lazy.stats,
                });
            }
            self.evaluate_path(&mut store, &mut lazy, &budget, x)?;
            if cfg!(debug_assertions) {
                self.check_tree(&mut store, &lazy, start);
            }
        }
    }
}

impl<L, M, H, G> Run<'_, L, M, H, G>
where
    L: Lattice,
    M: Metric<L::State, L::Edge>,
    H: Heuristic<L::State>,
    G: Goal<L::State>,
{
    /// Queues a tree vertex that is not expanded: on the frontier if it is a goal or has used
    /// its whole lookahead, else to be extended.
    fn place<St: Store<L, Vertex<L::Edge>>>(
        &self,
        store: &mut St,
        lazy: &mut Lazy<L::Edge>,
        slot: Slot,
    ) {
        let alpha = self.alpha;
        let vertex = store.record(slot);
        debug_assert!(vertex.in_tree && !vertex.expanded);
        vertex.version = vertex.version.wrapping_add(1);
        let key = key_of(vertex.g + vertex.h);
        if vertex.goal || vertex.budget >= alpha {
            vertex.queue = Queue::Frontier;
            lazy.frontier.push(Reverse((key, slot, vertex.version)));
        } else {
            vertex.queue = Queue::Extend;
            lazy.extend.push(Reverse((key, slot, vertex.version)));
        }
        lazy.stats.heap_pushes += 1;
    }

    /// Grows the tree best-first until the frontier's best is at least as good as the best
    /// vertex left to extend (ties go to evaluation).
    fn extend<St: Store<L, Vertex<L::Edge>>>(
        &mut self,
        store: &mut St,
        lazy: &mut Lazy<L::Edge>,
        budget: &Budget,
    ) -> Result<(), SearchError<L::State>> {
        let mut successors = Vec::new();
        loop {
            let Some(best) = Self::peek(store, &mut lazy.extend, Queue::Extend, &mut lazy.stats)
            else {
                return Ok(());
            };
            let frontier = Self::peek(store, &mut lazy.frontier, Queue::Frontier, &mut lazy.stats);
            if frontier.is_some_and(|f| best >= f) {
                return Ok(());
            }
            let Some(u) = Self::pop(store, &mut lazy.extend, Queue::Extend, &mut lazy.stats) else {
                return Ok(());
            };
            budget.check(&mut lazy.stats)?;
            lazy.stats.expansions += 1;
            let state = store.state(self.lattice, u)?;
            let record = !store.record(u).recorded;
            store.record(u).expanded = true;
            store.record(u).recorded = true;
            successors.clear();
            self.lattice.successors(&state, &mut successors);
            lazy.stats.generated += successors.len() as u64;
            for (index, (next, edge)) in successors.iter().enumerate() {
                let index = index as u32;
                let v = store.slot(self.lattice, next).ok_or_else(|| {
                    SearchError::UnindexedSuccessor {
                        from: state.clone(),
                        to: next.clone(),
                    }
                })?;
                let lower = self.edge_estimate(lazy, (&state, next, *edge), budget)?;
                if record {
                    Self::record_incoming(store, lazy, v, u, index, *edge, lower);
                }
                let (weight, evaluated) = match lazy.costs.get(&edge_key(u, index)) {
                    Some(Some(cost)) => {
                        lazy.stats.lazy.cache_hits += 1;
                        (*cost, true)
                    }
                    Some(None) => {
                        lazy.stats.lazy.cache_hits += 1;
                        continue;
                    }
                    None => (lower, false),
                };
                let g = store.record(u).g + weight;
                let target = *store.record(v);
                if target.in_tree && target.g <= g {
                    continue;
                }
                if target.h.is_nan() {
                    let h = estimate(&mut self.heuristic, next, &mut lazy.stats, budget)?;
                    let goal = self.goal.is_goal(next);
                    let vertex = store.record(v);
                    vertex.h = h;
                    vertex.goal = goal;
                }
                if store.record(v).h == f64::INFINITY {
                    continue;
                }
                let cut = if target.in_tree {
                    // A cheaper lazy path to a tree vertex: its descendants' costs are stale,
                    // so they are cut and re-attached (as after a costlier edge), which keeps
                    // every expanded vertex's edges into them represented.
                    Self::detach(store, v);
                    let cut = Self::subtree(store, v);
                    for &w in &cut {
                        Self::remove(store, w);
                    }
                    lazy.stats.reopened += u64::from(target.expanded);
                    cut
                } else {
                    Vec::new()
                };
                Self::attach(store, v, u, (*edge, index), weight, evaluated);
                self.place(store, lazy, v);
                if cut.len() > 1 {
                    lazy.stats.lazy.rewired += cut.len() as u64 - 1;
                    self.reattach(store, lazy, &cut[1..]);
                }
            }
        }
    }

    /// The metric's estimate of an edge, checked.
    fn edge_estimate(
        &self,
        lazy: &mut Lazy<L::Edge>,
        (from, to, edge): (&L::State, &L::State, L::Edge),
        budget: &Budget,
    ) -> Result<f64, SearchError<L::State>> {
        let estimate = self.metric.estimate(from, to, edge);
        if estimate.is_finite() && estimate >= 0.0 {
            return Ok(estimate);
        }
        budget.stop(&mut lazy.stats);
        Err(SearchError::InvalidEstimate {
            from: from.clone(),
            to: to.clone(),
            estimate,
            stats: lazy.stats,
        })
    }

    /// Remembers that expanded `from` has the edge (`index`) into `to`, for re-attaching `to`.
    fn record_incoming<St: Store<L, Vertex<L::Edge>>>(
        store: &mut St,
        lazy: &mut Lazy<L::Edge>,
        to: Slot,
        from: Slot,
        index: u32,
        edge: L::Edge,
        estimate: f64,
    ) {
        let vertex = store.record(to);
        if cfg!(debug_assertions)
            && vertex.incoming == u32::MAX
            && !vertex.in_tree
            && vertex.h.is_nan()
        {
            lazy.touched.push(to);
        }
        lazy.incoming.push(Incoming {
            from,
            index,
            edge,
            estimate,
            next: vertex.incoming,
        });
        vertex.incoming = (lazy.incoming.len() - 1) as u32;
    }

    /// Evaluates the first unevaluated edge on the tree path to `x`, or for a goal every one in
    /// turn until one costs other than its estimate; then updates or repairs the tree.
    fn evaluate_path<St: Store<L, Vertex<L::Edge>>>(
        &mut self,
        store: &mut St,
        lazy: &mut Lazy<L::Edge>,
        budget: &Budget,
        x: Slot,
    ) -> Result<(), SearchError<L::State>> {
        let mut unevaluated = Vec::new();
        let mut slot = x;
        while slot != NONE {
            let vertex = *store.record(slot);
            if !vertex.evaluated {
                unevaluated.push(slot);
            }
            slot = vertex.parent;
        }
        let all = store.record(x).goal;
        for &v in unevaluated.iter().rev() {
            let vertex = *store.record(v);
            let (from, to) = (
                store.state(self.lattice, vertex.parent)?,
                store.state(self.lattice, v)?,
            );
            let Some(edge) = vertex.edge else { break };
            let started = Instant::now();
            let cost = evaluate(
                &mut self.metric,
                (&from, &to, edge),
                &mut lazy.stats,
                budget,
            );
            lazy.stats.lazy.evaluation_time += started.elapsed();
            let cost = cost?;
            lazy.costs
                .insert(edge_key(vertex.parent, vertex.edge_index), cost);
            if cost == Some(vertex.weight) {
                self.update(store, lazy, v);
                if !all {
                    break;
                }
            } else {
                self.rewire(store, lazy, v);
                break;
            }
        }
        let vertex = *store.record(x);
        if vertex.in_tree && !vertex.expanded && vertex.queue == Queue::None {
            self.place(store, lazy, x);
        }
        Ok(())
    }

    /// The edge into `v` cost its estimate: one unevaluated edge fewer on every path below it.
    fn update<St: Store<L, Vertex<L::Edge>>>(
        &self,
        store: &mut St,
        lazy: &mut Lazy<L::Edge>,
        v: Slot,
    ) {
        store.record(v).evaluated = true;
        for w in Self::subtree(store, v) {
            lazy.stats.lazy.updated += 1;
            let vertex = store.record(w);
            vertex.budget -= 1;
            // Keys do not change; only a frontier vertex with lookahead left moves (and the
            // vertex just popped goes back).
            let moves = match vertex.queue {
                Queue::None => !vertex.expanded,
                Queue::Frontier => !vertex.goal && vertex.budget < self.alpha,
                Queue::Extend => false,
            };
            if moves {
                self.place(store, lazy, w);
            }
        }
    }

    /// The edge into `v` costs other than its estimate (or is blocked): cut `v`'s subtree and
    /// re-attach each cut vertex to its best parent outside the cut.
    fn rewire<St: Store<L, Vertex<L::Edge>>>(
        &self,
        store: &mut St,
        lazy: &mut Lazy<L::Edge>,
        v: Slot,
    ) {
        Self::detach(store, v);
        let cut = Self::subtree(store, v);
        for &w in &cut {
            Self::remove(store, w);
        }
        lazy.stats.lazy.rewired += cut.len() as u64;
        self.reattach(store, lazy, &cut);
    }

    /// Re-attaches each vertex of `cut` (all out of the tree) to its best parent among the
    /// expanded tree vertices, through an edge recorded in its incoming list (an evaluated one
    /// at its cost), and queues it; a vertex without one waits for the search to reach it again.
    fn reattach<St: Store<L, Vertex<L::Edge>>>(
        &self,
        store: &mut St,
        lazy: &mut Lazy<L::Edge>,
        cut: &[Slot],
    ) {
        let mut parents = Vec::with_capacity(cut.len());
        for &w in cut {
            let mut best: Option<Candidate<L::Edge>> = None;
            let mut next = store.record(w).incoming;
            while next != u32::MAX {
                let candidate = lazy.incoming[next as usize];
                next = candidate.next;
                let parent = *store.record(candidate.from);
                if !(parent.in_tree && parent.expanded) {
                    continue;
                }
                let (weight, evaluated) =
                    match lazy.costs.get(&edge_key(candidate.from, candidate.index)) {
                        Some(Some(cost)) => (*cost, true),
                        Some(None) => continue,
                        None => (candidate.estimate, false),
                    };
                if !evaluated && parent.budget >= self.alpha {
                    continue;
                }
                let g = parent.g + weight;
                let better = best.as_ref().is_none_or(|b| {
                    g.total_cmp(&b.g)
                        .then(candidate.from.cmp(&b.edge.from))
                        .is_lt()
                });
                if better {
                    best = Some(Candidate {
                        g,
                        edge: candidate,
                        weight,
                        evaluated,
                    });
                }
            }
            parents.push(best);
        }
        for (&w, best) in cut.iter().zip(parents) {
            if let Some(best) = best {
                let edge = (best.edge.edge, best.edge.index);
                Self::attach(store, w, best.edge.from, edge, best.weight, best.evaluated);
                self.place(store, lazy, w);
            }
        }
    }

    /// Debug check of the tree invariants: budgets count unevaluated edges, stay within the
    /// lookahead and match the queue a vertex is in; `g` is the parent's plus the edge's weight;
    /// evaluated weights are the cached costs; the children lists, walked from the start, reach
    /// every tree vertex once, each from its parent (so the tree has no cycle). `O(tree)`.
    fn check_tree<St: Store<L, Vertex<L::Edge>>>(
        &self,
        store: &mut St,
        lazy: &Lazy<L::Edge>,
        start: Slot,
    ) {
        let mut in_tree = 0_usize;
        for &slot in &lazy.touched {
            let vertex = *store.record(slot);
            if !vertex.in_tree {
                assert_eq!(vertex.queue, Queue::None, "{slot}: queued outside the tree");
                continue;
            }
            in_tree += 1;
            assert!(
                vertex.budget <= self.alpha,
                "{slot}: budget over the lookahead"
            );
            match vertex.queue {
                Queue::Frontier => assert!(vertex.goal || vertex.budget == self.alpha),
                Queue::Extend => assert!(!vertex.goal && vertex.budget < self.alpha),
                Queue::None => {}
            }
            assert!(
                !(vertex.expanded && vertex.queue != Queue::None),
                "{slot}: expanded and queued"
            );
            if slot == start {
                assert_eq!((vertex.g, vertex.budget, vertex.parent), (0.0, 0, NONE));
                continue;
            }
            let parent = *store.record(vertex.parent);
            assert!(
                parent.in_tree && parent.expanded,
                "{slot}: parent not an expanded tree vertex"
            );
            assert_eq!(
                vertex.budget,
                parent.budget + u32::from(!vertex.evaluated),
                "{slot}: budget"
            );
            assert_eq!(
                vertex.g.to_bits(),
                (parent.g + vertex.weight).to_bits(),
                "{slot}: g is not the parent's plus the edge"
            );
            let cached = lazy.costs.get(&edge_key(vertex.parent, vertex.edge_index));
            if vertex.evaluated {
                assert_eq!(
                    cached,
                    Some(&Some(vertex.weight)),
                    "{slot}: weight not the cost"
                );
            } else {
                assert_eq!(
                    cached, None,
                    "{slot}: an evaluated edge counted as unevaluated"
                );
            }
        }
        let mut reached = vec![start];
        let mut i = 0;
        while i < reached.len() {
            let mut child = store.record(reached[i]).first_child;
            while child != NONE {
                assert_eq!(
                    store.record(child).parent,
                    reached[i],
                    "{child}: wrong parent"
                );
                assert!(reached.len() <= in_tree, "a cycle in the tree");
                reached.push(child);
                child = store.record(child).next_sibling;
            }
            i += 1;
        }
        assert_eq!(
            reached.len(),
            in_tree,
            "tree vertices not reachable from the start"
        );
    }
}

/// Tree and queue upkeep.
impl<L: Lattice, M, H, G> Run<'_, L, M, H, G> {
    /// Pops the valid top of `heap` (whose entries are in `queue`), marking it unqueued.
    fn pop<St: Store<L, Vertex<L::Edge>>>(
        store: &mut St,
        heap: &mut Heap,
        queue: Queue,
        stats: &mut Stats,
    ) -> Option<Slot> {
        while let Some(Reverse((_, slot, version))) = heap.pop() {
            let vertex = store.record(slot);
            if vertex.version == version && vertex.queue == queue {
                vertex.queue = Queue::None;
                return Some(slot);
            }
            stats.stale_pops += 1;
        }
        None
    }

    /// The key of the valid top of `heap`, dropping stale entries on the way.
    fn peek<St: Store<L, Vertex<L::Edge>>>(
        store: &mut St,
        heap: &mut Heap,
        queue: Queue,
        stats: &mut Stats,
    ) -> Option<u64> {
        while let Some(&Reverse((key, slot, version))) = heap.peek() {
            let vertex = store.record(slot);
            if vertex.version == version && vertex.queue == queue {
                return Some(key);
            }
            heap.pop();
            stats.stale_pops += 1;
        }
        None
    }

    /// Makes `v` a child of `parent` through the edge (`edge`, `index`) of weight `weight`.
    fn attach<St: Store<L, Vertex<L::Edge>>>(
        store: &mut St,
        v: Slot,
        parent: Slot,
        (edge, index): (L::Edge, u32),
        weight: f64,
        evaluated: bool,
    ) {
        let above = *store.record(parent);
        let sibling = above.first_child;
        if sibling != NONE {
            store.record(sibling).previous_sibling = v;
        }
        store.record(parent).first_child = v;
        let vertex = store.record(v);
        vertex.g = above.g + weight;
        vertex.parent = parent;
        vertex.edge = Some(edge);
        vertex.edge_index = index;
        vertex.weight = weight;
        vertex.evaluated = evaluated;
        vertex.budget = above.budget + u32::from(!evaluated);
        vertex.in_tree = true;
        vertex.expanded = false;
        vertex.first_child = NONE;
        vertex.next_sibling = sibling;
        vertex.previous_sibling = NONE;
    }

    /// Unlinks `v` from its parent's children.
    fn detach<St: Store<L, Vertex<L::Edge>>>(store: &mut St, v: Slot) {
        let vertex = *store.record(v);
        if vertex.previous_sibling == NONE {
            if vertex.parent != NONE {
                store.record(vertex.parent).first_child = vertex.next_sibling;
            }
        } else {
            store.record(vertex.previous_sibling).next_sibling = vertex.next_sibling;
        }
        if vertex.next_sibling != NONE {
            store.record(vertex.next_sibling).previous_sibling = vertex.previous_sibling;
        }
        let vertex = store.record(v);
        vertex.next_sibling = NONE;
        vertex.previous_sibling = NONE;
    }

    /// `v` and its descendants, `v` first, parents before children.
    fn subtree<St: Store<L, Vertex<L::Edge>>>(store: &mut St, v: Slot) -> Vec<Slot> {
        let mut cut = vec![v];
        let mut i = 0;
        while i < cut.len() {
            let mut child = store.record(cut[i]).first_child;
            while child != NONE {
                cut.push(child);
                child = store.record(child).next_sibling;
            }
            i += 1;
        }
        cut
    }

    /// Takes `w` out of the tree and its queue (its children are left to the caller).
    fn remove<St: Store<L, Vertex<L::Edge>>>(store: &mut St, w: Slot) {
        let vertex = store.record(w);
        vertex.in_tree = false;
        vertex.expanded = false;
        vertex.queue = Queue::None;
        vertex.version = vertex.version.wrapping_add(1);
        vertex.first_child = NONE;
        vertex.next_sibling = NONE;
        vertex.previous_sibling = NONE;
        vertex.parent = NONE;
        vertex.g = f64::INFINITY;
    }
}
