//! Lazy Receding-Horizon A\* (LRA\*), with Lazy Weighted A\* (lookahead 1) and LazySP with the
//! forward selector (infinite lookahead) as its extremes.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::time::Instant;

use super::queue::{Frontier, key_of};
use super::run::{
    BestFirst, Budget, Settings, dispatch, estimate, evaluate, extended, limits_builder,
    record_metric,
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
struct Lazy<E> {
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

impl<L, M, H, G> Run<'_, L, M, H, G>
where
    L: Lattice,
    M: Metric<L::State, L::Edge>,
    H: Heuristic<L::State>,
    G: Goal<L::State>,
{
    /// Queues a tree vertex that is not expanded: on the frontier if it is a goal or has used
    /// its whole lookahead, else to be extended.
    fn place<St: Store<L, Vertex>>(&self, store: &mut St, lazy: &mut Lazy<L::Edge>, slot: Slot) {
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
    fn extend<St: Store<L, Vertex>>(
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
            let vertex = store.record(u);
            vertex.expanded = true;
            let record = vertex.first_out == NO_EDGE;
            successors.clear();
            self.lattice.successors(&state, &mut successors);
            lazy.stats.generated += successors.len() as u64;
            if record {
                let vertex = store.record(u);
                vertex.first_out = lazy.edges.len() as u32;
                vertex.out_degree = successors.len() as u32;
            }
            let vertex = *store.record(u);
            let changed = || SearchError::SuccessorsChanged {
                state: state.clone(),
            };
            if vertex.out_degree as usize != successors.len() {
                return Err(changed());
            }
            for (index, (next, edge)) in successors.iter().enumerate() {
                let v = store.slot(self.lattice, next).ok_or_else(|| {
                    SearchError::UnindexedSuccessor {
                        from: state.clone(),
                        to: next.clone(),
                    }
                })?;
                let id = vertex.first_out + index as u32;
                if record {
                    let estimate = self.edge_estimate(lazy, (&state, next, *edge), budget)?;
                    Self::record_edge(
                        store,
                        lazy,
                        u,
                        EdgeRecord {
                            to: v,
                            edge: *edge,
                            estimate,
                            cost: Evaluation::Pending,
                        },
                    );
                }
                let out = lazy.edges[id as usize];
                if out.to != v {
                    return Err(changed());
                }
                let Some((weight, evaluated)) = out.weight() else {
                    lazy.stats.lazy.cache_hits += 1;
                    continue;
                };
                lazy.stats.lazy.cache_hits += u64::from(evaluated);
                let g = extended(
                    store.record(u).g,
                    weight,
                    (&state, next),
                    &mut lazy.stats,
                    budget,
                )?;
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
                    // A cheaper lazy path to a tree vertex: its descendants' costs are stale and
                    // can only fall, so they are cut, re-attached and expanded again.
                    lazy.stats.reopened += u64::from(target.expanded);
                    Self::cut(store, v, false)
                } else {
                    Vec::new()
                };
                Self::attach(store, v, u, id, weight, evaluated);
                self.place(store, lazy, v);
                if cut.len() > 1 {
                    lazy.stats.lazy.rewired += cut.len() as u64 - 1;
                    self.repair(store, lazy, &cut[1..]);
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

    /// Files the record of an edge out of a vertex expanded for the first time.
    fn record_edge<St: Store<L, Vertex>>(
        store: &mut St,
        lazy: &mut Lazy<L::Edge>,
        from: Slot,
        edge: EdgeRecord<L::Edge>,
    ) {
        let vertex = store.record(edge.to);
        if cfg!(debug_assertions)
            && vertex.incoming == NO_EDGE
            && !vertex.in_tree
            && vertex.h.is_nan()
        {
            lazy.touched.push(edge.to);
        }
        lazy.links.push(Link {
            from,
            next_into: vertex.incoming,
        });
        vertex.incoming = lazy.edges.len() as u32;
        lazy.edges.push(edge);
    }

    /// Evaluates the first unevaluated edge on the tree path to `x`, or for a goal every one in
    /// turn until one costs other than its estimate; then updates or repairs the tree.
    fn evaluate_path<St: Store<L, Vertex>>(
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
            // Only the start has no parent edge.
            if vertex.parent_edge != NO_EDGE
                && lazy.edges[vertex.parent_edge as usize].cost == Evaluation::Pending
            {
                unevaluated.push(slot);
            }
            slot = vertex.parent;
        }
        let all = store.record(x).goal;
        for &v in unevaluated.iter().rev() {
            let vertex = *store.record(v);
            let id = vertex.parent_edge as usize;
            let edge = lazy.edges[id];
            let (from, to) = (
                store.state(self.lattice, vertex.parent)?,
                store.state(self.lattice, v)?,
            );
            let started = Instant::now();
            let cost = evaluate(
                &mut self.metric,
                (&from, &to, edge.edge),
                &mut lazy.stats,
                budget,
            );
            lazy.stats.lazy.evaluation_time += started.elapsed();
            let cost = cost?;
            lazy.edges[id].cost = cost.map_or(Evaluation::Blocked, Evaluation::Cost);
            if cost == Some(edge.estimate) {
                self.update(store, lazy, v);
                if !all {
                    break;
                }
            } else {
                let rises = cost.is_none_or(|cost| cost > edge.estimate);
                self.rewire(store, lazy, v, rises);
                break;
            }
        }
        Ok(())
    }

    /// The edge into `v` cost its estimate: one unevaluated edge fewer on every path below it.
    fn update<St: Store<L, Vertex>>(&self, store: &mut St, lazy: &mut Lazy<L::Edge>, v: Slot) {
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
    /// repair it. If the edge `rises` (costs more or is blocked), costs in the cut can only
    /// rise, so its expanded vertices may stay expanded; costs that fall must be passed on by
    /// expanding again.
    fn rewire<St: Store<L, Vertex>>(
        &self,
        store: &mut St,
        lazy: &mut Lazy<L::Edge>,
        v: Slot,
        rises: bool,
    ) {
        let cut = Self::cut(store, v, rises);
        lazy.stats.lazy.rewired += cut.len() as u64;
        self.repair(store, lazy, &cut);
    }

    /// Re-attaches the vertices of `cut` (all out of the tree) in order of their new cost, as a
    /// Dijkstra search within the cut would: each to its cheapest parent among the expanded tree
    /// vertices, through a recorded edge (an evaluated one at its cost). A cut vertex whose
    /// `expanded` flag is still set was expanded before the cut: it stays expanded if its new
    /// path leaves it lookahead, and then offers its edges to the rest of the cut; every other
    /// vertex is queued. A vertex that finds no parent waits for the search to reach it again.
    fn repair<St: Store<L, Vertex>>(&self, store: &mut St, lazy: &mut Lazy<L::Edge>, cut: &[Slot]) {
        let mut heap = std::mem::take(&mut lazy.repair);
        for &w in cut {
            let mut id = store.record(w).incoming;
            while id != NO_EDGE {
                let link = lazy.links[id as usize];
                Self::offer(store, &mut heap, lazy, (link.from, w), id);
                id = link.next_into;
            }
        }
        while let Some(Reverse((key, w))) = heap.pop() {
            let vertex = *store.record(w);
            if vertex.in_tree || key != key_of(vertex.g) {
                continue;
            }
            let (id, was_expanded) = (vertex.parent_edge, vertex.expanded);
            let edge = lazy.edges[id as usize];
            let Some((weight, evaluated)) = edge.weight() else {
                unreachable!("the repair is offered no blocked edge");
            };
            Self::attach(
                store,
                w,
                lazy.links[id as usize].from,
                id,
                weight,
                evaluated,
            );
            let vertex = store.record(w);
            if was_expanded && vertex.budget < self.alpha {
                vertex.expanded = true;
                let (first, degree) = (vertex.first_out, vertex.out_degree);
                for id in first..first + degree {
                    let to = lazy.edges[id as usize].to;
                    Self::offer(store, &mut heap, lazy, (w, to), id);
                }
            } else {
                self.place(store, lazy, w);
            }
        }
        for &w in cut {
            let vertex = store.record(w);
            vertex.expanded &= vertex.in_tree;
        }
        lazy.repair = heap;
    }

    /// Offers `edge` (record `id`) to the repair as its target's parent edge: taken as the
    /// target's tentative parent (its `g` and `parent_edge`) if the target is out of the tree
    /// with a finite heuristic, the source is an expanded tree vertex (so the path stays within
    /// the lookahead), the edge is not blocked, and it is cheaper than the tentative parent (or
    /// as cheap, from a lower slot).
    fn offer<St: Store<L, Vertex>>(
        store: &mut St,
        heap: &mut RepairHeap,
        lazy: &mut Lazy<L::Edge>,
        (from, to): (Slot, Slot),
        id: u32,
    ) {
        let target = *store.record(to);
        if target.in_tree || !target.h.is_finite() {
            return;
        }
        let parent = *store.record(from);
        if !(parent.in_tree && parent.expanded) {
            return;
        }
        let Some((weight, _)) = lazy.edges[id as usize].weight() else {
            return;
        };
        let g = parent.g + weight;
        if g == f64::INFINITY {
            lazy.overflow = Some((from, to));
            return;
        }
        let better = g
            .total_cmp(&target.g)
            .then_with(|| from.cmp(&lazy.links[target.parent_edge as usize].from))
            .is_lt();
        if better {
            let target = store.record(to);
            target.g = g;
            target.parent_edge = id;
            heap.push(Reverse((key_of(g), to)));
        }
    }

    /// Debug check of the tree invariants: a tree vertex is either expanded or queued, a vertex
    /// out of the tree neither; budgets count unevaluated edges, stay within the lookahead and
    /// match the queue a vertex is in; `g` is the parent's plus the edge's weight; every edge out
    /// of an expanded vertex is satisfied; the children lists, walked from the start, reach every
    /// tree vertex once, each from its parent (so the tree has no cycle). `O(edges recorded)`.
    fn check_tree<St: Store<L, Vertex>>(&self, store: &mut St, lazy: &Lazy<L::Edge>, start: Slot) {
        let mut in_tree = 0_usize;
        for &slot in &lazy.touched {
            let vertex = *store.record(slot);
            if !vertex.in_tree {
                assert_eq!(vertex.queue, Queue::None, "{slot}: queued outside the tree");
                assert!(!vertex.expanded, "{slot}: expanded outside the tree");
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
            assert_ne!(
                vertex.expanded,
                vertex.queue != Queue::None,
                "{slot}: expanded and queued, or neither"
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
            let edge = lazy.edges[vertex.parent_edge as usize];
            assert_eq!(
                (lazy.links[vertex.parent_edge as usize].from, edge.to),
                (vertex.parent, slot),
                "{slot}: parent edge"
            );
            let Some((weight, evaluated)) = edge.weight() else {
                panic!("{slot}: hangs from a blocked edge");
            };
            assert_eq!(
                vertex.budget,
                parent.budget + u32::from(!evaluated),
                "{slot}: budget"
            );
            assert_eq!(
                vertex.g.to_bits(),
                (parent.g + weight).to_bits(),
                "{slot}: g is not the parent's plus the edge"
            );
        }
        // What lets the repair keep vertices expanded: every edge out of an expanded vertex
        // leads into the tree, at no lower cost than through that edge.
        for &slot in &lazy.touched {
            let vertex = *store.record(slot);
            if !(vertex.in_tree && vertex.expanded) {
                continue;
            }
            assert!(
                vertex.budget < self.alpha,
                "{slot}: expanded at the lookahead"
            );
            let out = vertex.first_out..vertex.first_out + vertex.out_degree;
            for edge in &lazy.edges[out.start as usize..out.end as usize] {
                let target = *store.record(edge.to);
                if let Some((weight, _)) = edge.weight()
                    && target.h < f64::INFINITY
                {
                    assert!(
                        target.in_tree && target.g <= vertex.g + weight,
                        "{}: costs less through expanded {slot}",
                        edge.to
                    );
                }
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
    fn pop<St: Store<L, Vertex>>(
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
    fn peek<St: Store<L, Vertex>>(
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

    /// Makes `v` a child of `parent` through the edge record `parent_edge` of weight `weight`.
    fn attach<St: Store<L, Vertex>>(
        store: &mut St,
        v: Slot,
        parent: Slot,
        parent_edge: u32,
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
        vertex.parent_edge = parent_edge;
        vertex.budget = above.budget + u32::from(!evaluated);
        vertex.in_tree = true;
        vertex.expanded = false;
        vertex.first_child = NONE;
        vertex.next_sibling = sibling;
        vertex.previous_sibling = NONE;
    }

    /// Unlinks `v` from its parent's children.
    fn detach<St: Store<L, Vertex>>(store: &mut St, v: Slot) {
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
    fn subtree<St: Store<L, Vertex>>(store: &mut St, v: Slot) -> Vec<Slot> {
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

    /// Cuts `v` and its subtree out of the tree and their queues, and returns them, `v` first,
    /// parents before children. Where the cut's costs can only rise, `keep_expanded` leaves their
    /// `expanded` flags for the repair to read; else they are cleared (each must be expanded
    /// again).
    fn cut<St: Store<L, Vertex>>(store: &mut St, v: Slot, keep_expanded: bool) -> Vec<Slot> {
        Self::detach(store, v);
        let cut = Self::subtree(store, v);
        for &w in &cut {
            let vertex = store.record(w);
            vertex.in_tree = false;
            vertex.expanded &= keep_expanded;
            vertex.queue = Queue::None;
            vertex.version = vertex.version.wrapping_add(1);
            vertex.first_child = NONE;
            vertex.next_sibling = NONE;
            vertex.previous_sibling = NONE;
            vertex.parent = NONE;
            vertex.g = f64::INFINITY;
        }
        cut
    }
}
