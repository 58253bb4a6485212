//! LazySP: the lazy shortest path algorithm with Dellin & Srinivasa's edge selectors.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::time::Instant;

use rustc_hash::FxHashMap;

use super::run::{Budget, Settings, estimate, evaluate, extended, limits_builder, record_metric};
use super::{Goal, Heuristic, Lattice, Metric, Path, SearchError, Stats};

/// Which edges of the lazy shortest path [`LazySp`] evaluates in an iteration.
///
/// The four simple selectors of Dellin & Srinivasa (ICAPS 2016, Algorithm 2; Dellin's thesis,
/// §3.2). "Unevaluated" is about the candidate path: its first unevaluated edge is the one
/// nearest the start.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Selector {
    /// The first unevaluated edge. LazySP with it evaluates the edges
    /// [`LraStar`](super::LraStar) evaluates at [`INFINITE_LOOKAHEAD`](super::INFINITE_LOOKAHEAD).
    #[default]
    Forward,
    /// The last unevaluated edge (the one nearest the goal).
    Reverse,
    /// Forward on the first, third, ... iteration, Reverse on the others.
    Alternate,
    /// Every out-edge of the source of the first unevaluated edge: the edges a conventional
    /// vertex expansion evaluates. Some of them may be evaluated already; those are not
    /// evaluated again but counted in [`LazyStats::cache_hits`](super::LazyStats::cache_hits)
    /// (Dellin's implementation evaluates them again, and counts them).
    Expand,
}

/// LazySP (Lazy Shortest Path): repeatedly finds a shortest path on lazy weights (true costs on
/// the edges evaluated so far, the metric's cheap [estimates](Metric::estimate) on the others)
/// and evaluates the edges of that path that a [`Selector`] chooses, until the shortest path is
/// wholly evaluated.
///
/// Each iteration runs A\* from scratch on the lazy weights with the heuristic, over the part of
/// the lattice reached so far (each state's successors are listed once and kept). The result is
/// optimal when no estimate exceeds its edge's true cost and the heuristic is admissible for
/// the estimates (a lower bound on the estimated cost to go); with estimates at most `ε` times
/// the costs, it costs at most `ε` times the optimum (Dellin & Srinivasa, Theorem 2).
///
/// Each edge is evaluated at most once. [`Stats::edge_evaluations`] counts the calls to
/// [`Metric::cost`], and [`LazyStats::cache_hits`](super::LazyStats::cache_hits) the edges the
/// selector chose when they were evaluated already, which only [`Selector::Expand`] does. Their
/// sum is what Dellin & Srinivasa's published counts count: Dellin's code evaluates, and logs,
/// every selected edge.
///
/// # Undirected graphs
///
/// A lattice lists an undirected edge as two directed ones, `u → v` and `v → u`. By default
/// they are separate edges with separate evaluations. With [`undirected`](Self::undirected) the
/// search treats them as one, as Dellin's roadmaps do: evaluating either evaluates both, at one
/// call to [`Metric::cost`]. The `k`-th edge from `u` to `v` among `u`'s successors is paired
/// with the `k`-th edge from `v` to `u` among `v`'s.
///
/// # Ties
///
/// Among equal `f = g + h` the state discovered first is expanded first, and a state keeps its
/// parent on an equal cost. Identical inputs give identical evaluation sequences.
///
/// # Complexity
///
/// An iteration is an A\* search, `O((V + E) log V)` in the `V` states and `E` edges reached,
/// and evaluates at least one new edge; so `k` evaluations cost at most `k + 1` such searches.
/// Space: a record per state reached and per edge listed, kept across iterations.
///
/// # Example
///
/// ```
/// use covplan::lattice::{Grid, GridDistance, Neighbourhood};
/// use covplan::search::{AStar, GoalState, LazySp, Selector};
///
/// let grid = Grid::new([20, 20], Neighbourhood::Full)?.with_hashed_multipliers(7, 1.0..3.0)?;
/// let (start, goal) = (grid.cell([0, 0]).unwrap(), grid.cell([19, 15]).unwrap());
/// let h = GridDistance::new(&grid, goal);
/// let astar = AStar::new(&grid, grid.metric(), h).search(&start, GoalState(goal))?;
/// for selector in [Selector::Forward, Selector::Reverse, Selector::Alternate, Selector::Expand] {
///     let lazy = LazySp::new(&grid, grid.metric(), h)
///         .selector(selector)
///         .search(&start, GoalState(goal))?;
///     assert!((lazy.cost - astar.cost).abs() < 1e-9);
///     if selector != Selector::Expand {
///         // Only Expand can select an edge it has evaluated already.
///         assert_eq!(lazy.stats.lazy.cache_hits, 0);
///     }
/// }
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// References: C. M. Dellin, S. S. Srinivasa, "A Unifying Formalism for Shortest Path Problems
/// with Expensive Edge Evaluations via Lazy Best-First Search over Paths with Edge Selectors",
/// *ICAPS* 2016; C. M. Dellin, *Completing Manipulation Tasks Efficiently in Complex
/// Environments*, doctoral thesis, Carnegie Mellon University, 2016, chapter 3.
#[derive(Debug)]
pub struct LazySp<'a, L, M, H> {
    lattice: &'a L,
    metric: M,
    heuristic: H,
    selector: Selector,
    undirected: bool,
    settings: Settings,
}

impl<'a, L, M, H> LazySp<'a, L, M, H>
where
    L: Lattice,
    M: Metric<L::State, L::Edge>,
    H: Heuristic<L::State>,
{
    /// LazySP with the [forward](Selector::Forward) selector on `lattice`, with estimates and
    /// costs from `metric` and the heuristic `heuristic` (`Zero` for Dijkstra as the inner
    /// search).
    pub fn new(lattice: &'a L, metric: M, heuristic: H) -> Self {
        Self {
            lattice,
            metric,
            heuristic,
            selector: Selector::Forward,
            undirected: false,
            settings: Settings::default(),
        }
    }

    /// Sets the edge selector.
    #[must_use]
    pub fn selector(mut self, selector: Selector) -> Self {
        self.selector = selector;
        self
    }

    /// Whether `u → v` and `v → u` are one edge, evaluated once (see
    /// [Undirected graphs](Self#undirected-graphs)); `false` by default.
    #[must_use]
    pub fn undirected(mut self, undirected: bool) -> Self {
        self.undirected = undirected;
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
    /// The path, its cost (a sum of true costs, every edge on it evaluated) and the statistics:
    /// the expansions, pushes and heuristic calls of all the inner searches together, and the
    /// edges selected again in [`Stats::lazy`](super::Stats::lazy).
    ///
    /// # Errors
    ///
    /// [`SearchError::RouteDependentMetric`] for a metric whose costs depend on the route,
    /// [`SearchError::NoPath`], the limit errors (the expansion limit counts the expansions of
    /// all the inner searches), [`SearchError::InvalidCost`], [`SearchError::InvalidEstimate`],
    /// [`SearchError::InvalidHeuristic`], [`SearchError::CostBelowMinimum`],
    /// [`SearchError::CostOverflow`], and the input errors ([`SearchError::StartNotInLattice`],
    /// [`SearchError::InvalidLimit`], [`SearchError::InvalidMinimumCost`],
    /// [`SearchError::UnindexedSuccessor`]).
    pub fn search(
        &mut self,
        start: &L::State,
        mut goal: impl Goal<L::State>,
    ) -> Result<Path<L::State>, SearchError<L::State>> {
        self.settings.limits.validate()?;
        if self.metric.route_dependent() {
            return Err(SearchError::RouteDependentMetric);
        }
        if !self.lattice.contains(start) {
            return Err(SearchError::StartNotInLattice {
                start: start.clone(),
            });
        }
        let before = self.metric.stats();
        let budget = Budget::start(self.settings.limits, self.metric.min_cost())?;
        let mut run = Run {
            lattice: self.lattice,
            metric: &mut self.metric,
            heuristic: &mut self.heuristic,
            undirected: self.undirected,
            budget,
            graph: Graph::default(),
            stats: Stats::default(),
        };
        let result = run.solve(start, &mut goal, self.selector);
        record_metric(result, self.metric.stats().since(&before))
    }
}

/// No edge record (the start's parent edge).
const NO_EDGE: u32 = u32::MAX;

/// What is known of an edge's true cost.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Evaluation {
    Pending,
    Cost(f64),
    Blocked,
}

/// An edge out of a listed state.
#[derive(Clone, Copy, Debug)]
struct EdgeRecord<E> {
    from: u32,
    to: u32,
    edge: E,
    estimate: f64,
    /// Where its evaluation is kept: its own, or shared with its twin in an undirected graph.
    evaluation: u32,
}

/// The part of the lattice reached so far, kept across iterations.
#[derive(Debug)]
struct Graph<S, E> {
    states: Vec<S>,
    ids: FxHashMap<S, u32>,
    /// The heuristic's value per state, NaN until computed.
    h: Vec<f64>,
    /// Each state's out-edges, `out[v].0..out[v].1` in `edges`; `None` until listed.
    out: Vec<Option<(u32, u32)>>,
    edges: Vec<EdgeRecord<E>>,
    evaluations: Vec<Evaluation>,
    /// The evaluation of each undirected edge `(smaller id, larger id, rank among parallels)`.
    twins: FxHashMap<(u32, u32, u32), u32>,
}

impl<S, E> Default for Graph<S, E> {
    fn default() -> Self {
        Self {
            states: Vec::new(),
            ids: FxHashMap::default(),
            h: Vec::new(),
            out: Vec::new(),
            edges: Vec::new(),
            evaluations: Vec::new(),
            twins: FxHashMap::default(),
        }
    }
}

/// One call of [`LazySp::search`].
struct Run<'r, L: Lattice, M, H> {
    lattice: &'r L,
    metric: &'r mut M,
    heuristic: &'r mut H,
    undirected: bool,
    budget: Budget,
    graph: Graph<L::State, L::Edge>,
    stats: Stats,
}

/// The inner search's records, indexed by state id; valid where `stamp` is the iteration's.
#[derive(Default)]
struct Scratch {
    stamp: Vec<u64>,
    g: Vec<f64>,
    parent: Vec<u32>,
    closed: Vec<bool>,
    heap: BinaryHeap<Reverse<(u64, u32)>>,
}

impl<L, M, H> Run<'_, L, M, H>
where
    L: Lattice,
    M: Metric<L::State, L::Edge>,
    H: Heuristic<L::State>,
{
    fn solve(
        &mut self,
        start: &L::State,
        goal: &mut impl Goal<L::State>,
        selector: Selector,
    ) -> Result<Path<L::State>, SearchError<L::State>> {
        if goal.is_goal(start) {
            self.budget.stop(&mut self.stats);
            return Ok(Path {
                states: vec![start.clone()],
                cost: 0.0,
                stats: self.stats,
            });
        }
        let start_id = self.intern(start);
        let mut scratch = Scratch::default();
        let mut path = Vec::new();
        let mut selected = Vec::new();
        let mut iteration: u64 = 0;
        loop {
            iteration += 1;
            let Some(cost) = self.shortest(start_id, goal, iteration, &mut scratch, &mut path)?
            else {
                self.budget.stop(&mut self.stats);
                return Err(SearchError::NoPath { stats: self.stats });
            };
            let pending = |&e: &u32| {
                let record = &self.graph.edges[e as usize];
                self.graph.evaluations[record.evaluation as usize] == Evaluation::Pending
            };
            let (Some(&first), Some(&last)) = (path.iter().find(|e| pending(e)), {
                path.iter().rev().find(|e| pending(e))
            }) else {
                let mut states = Vec::with_capacity(path.len() + 1);
                states.push(start.clone());
                states.extend(
                    path.iter().map(|&e| {
                        self.graph.states[self.graph.edges[e as usize].to as usize].clone()
                    }),
                );
                self.budget.stop(&mut self.stats);
                return Ok(Path {
                    states,
                    cost,
                    stats: self.stats,
                });
            };
            selected.clear();
            match selector {
                Selector::Forward => selected.push(first),
                Selector::Reverse => selected.push(last),
                Selector::Alternate => selected.push(if iteration % 2 == 1 { first } else { last }),
                Selector::Expand => {
                    let frontier = self.graph.edges[first as usize].from;
                    if let Some((begin, end)) = self.graph.out[frontier as usize] {
                        selected.extend(begin..end);
                    }
                }
            }
            for &e in &selected {
                self.evaluate(e)?;
            }
        }
    }

    /// Evaluates edge record `e` unless it (or its twin) has been.
    fn evaluate(&mut self, e: u32) -> Result<(), SearchError<L::State>> {
        let record = self.graph.edges[e as usize];
        let slot = record.evaluation as usize;
        if self.graph.evaluations[slot] != Evaluation::Pending {
            self.stats.lazy.cache_hits += 1;
            return Ok(());
        }
        let (from, to) = (
            &self.graph.states[record.from as usize],
            &self.graph.states[record.to as usize],
        );
        let started = Instant::now();
        let cost = evaluate(
            &mut *self.metric,
            (from, to, record.edge),
            &mut self.stats,
            &self.budget,
        );
        self.stats.lazy.evaluation_time += started.elapsed();
        self.graph.evaluations[slot] = match cost? {
            Some(cost) => Evaluation::Cost(cost),
            None => Evaluation::Blocked,
        };
        Ok(())
    }

    /// The id of `state`, given one if it has none.
    fn intern(&mut self, state: &L::State) -> u32 {
        if let Some(&id) = self.graph.ids.get(state) {
            return id;
        }
        let id = self.graph.states.len() as u32;
        self.graph.states.push(state.clone());
        self.graph.ids.insert(state.clone(), id);
        self.graph.h.push(f64::NAN);
        self.graph.out.push(None);
        id
    }

    /// Lists the out-edges of `v` (once), with their checked estimates.
    fn list(&mut self, v: u32) -> Result<(u32, u32), SearchError<L::State>> {
        if let Some(range) = self.graph.out[v as usize] {
            return Ok(range);
        }
        let state = self.graph.states[v as usize].clone();
        let mut successors = Vec::new();
        self.lattice.successors(&state, &mut successors);
        let begin = self.graph.edges.len() as u32;
        let dense = self.lattice.index_count().is_some();
        for (next, edge) in successors {
            // A search holds at most 2^32 - 2 states, as the other searches' stores do.
            if (dense && self.lattice.index_of(&next).is_none())
                || self.graph.states.len() >= u32::MAX as usize - 1
            {
                return Err(SearchError::UnindexedSuccessor {
                    from: state,
                    to: next,
                });
            }
            let estimate = self.metric.estimate(&state, &next, edge);
            if estimate.is_nan() || estimate < 0.0 {
                self.budget.stop(&mut self.stats);
                return Err(SearchError::InvalidEstimate {
                    from: state,
                    to: next,
                    estimate,
                    stats: self.stats,
                });
            }
            let to = self.intern(&next);
            let evaluation = self.evaluation_slot(begin, v, to);
            let slot = &mut self.graph.evaluations[evaluation as usize];
            if estimate == f64::INFINITY && *slot == Evaluation::Pending {
                // Known blocked (and so its twin, in an undirected graph): never evaluated.
                *slot = Evaluation::Blocked;
            }
            self.graph.edges.push(EdgeRecord {
                from: v,
                to,
                edge,
                estimate,
                evaluation,
            });
        }
        let range = (begin, self.graph.edges.len() as u32);
        self.graph.out[v as usize] = Some(range);
        Ok(range)
    }

    /// Where the evaluation of the next edge `v → to` (out-edges of `v` from `begin`) is kept.
    fn evaluation_slot(&mut self, begin: u32, v: u32, to: u32) -> u32 {
        let fresh = self.graph.evaluations.len() as u32;
        if !self.undirected {
            self.graph.evaluations.push(Evaluation::Pending);
            return fresh;
        }
        let rank = self.graph.edges[begin as usize..]
            .iter()
            .filter(|e| e.to == to)
            .count() as u32;
        let slot = *self
            .graph
            .twins
            .entry((v.min(to), v.max(to), rank))
            .or_insert(fresh);
        if slot == fresh {
            self.graph.evaluations.push(Evaluation::Pending);
        }
        slot
    }

    /// The heuristic at `v`, computed once.
    fn h(&mut self, v: u32) -> Result<f64, SearchError<L::State>> {
        let cached = self.graph.h[v as usize];
        if !cached.is_nan() {
            return Ok(cached);
        }
        let value = estimate(
            &mut *self.heuristic,
            &self.graph.states[v as usize],
            &mut self.stats,
            &self.budget,
        )?;
        self.graph.h[v as usize] = value;
        Ok(value)
    }

    /// A\* on the lazy weights from `start` to a goal: its cost, and in `path` its edge records
    /// from the start; `None` if no goal is reachable. Re-opens a closed state that gets a
    /// cheaper route, so a heuristic that is admissible but not consistent is fine.
    fn shortest(
        &mut self,
        start: u32,
        goal: &mut impl Goal<L::State>,
        stamp: u64,
        scratch: &mut Scratch,
        path: &mut Vec<u32>,
    ) -> Result<Option<f64>, SearchError<L::State>> {
        scratch.heap.clear();
        let h = self.h(start)?;
        if h == f64::INFINITY {
            return Ok(None);
        }
        self.touch(scratch, start, stamp);
        scratch.g[start as usize] = 0.0;
        scratch.heap.push(Reverse((h.to_bits(), start)));
        self.stats.heap_pushes += 1;
        while let Some(Reverse((f, u))) = scratch.heap.pop() {
            let g = scratch.g[u as usize];
            if scratch.closed[u as usize] || f != (g + self.graph.h[u as usize]).to_bits() {
                self.stats.stale_pops += 1;
                continue;
            }
            if goal.is_goal(&self.graph.states[u as usize]) {
                path.clear();
                let mut v = u;
                while scratch.parent[v as usize] != NO_EDGE {
                    let e = scratch.parent[v as usize];
                    path.push(e);
                    v = self.graph.edges[e as usize].from;
                }
                path.reverse();
                return Ok(Some(g));
            }
            self.budget.check(&mut self.stats)?;
            self.stats.expansions += 1;
            scratch.closed[u as usize] = true;
            let (begin, end) = self.list(u)?;
            self.stats.generated += u64::from(end - begin);
            for e in begin..end {
                let record = self.graph.edges[e as usize];
                let weight = match self.graph.evaluations[record.evaluation as usize] {
                    Evaluation::Pending => record.estimate,
                    Evaluation::Cost(cost) => cost,
                    Evaluation::Blocked => continue,
                };
                let to = record.to;
                self.touch(scratch, to, stamp);
                let through = extended(
                    g,
                    weight,
                    (
                        &self.graph.states[u as usize],
                        &self.graph.states[to as usize],
                    ),
                    &mut self.stats,
                    &self.budget,
                )?;
                if through >= scratch.g[to as usize] {
                    continue;
                }
                let h = self.h(to)?;
                if h == f64::INFINITY {
                    continue;
                }
                if scratch.closed[to as usize] {
                    scratch.closed[to as usize] = false;
                    self.stats.reopened += 1;
                }
                scratch.g[to as usize] = through;
                scratch.parent[to as usize] = e;
                scratch.heap.push(Reverse(((through + h).to_bits(), to)));
                self.stats.heap_pushes += 1;
            }
        }
        Ok(None)
    }

    /// Makes `v`'s inner-search record valid for iteration `stamp`, unreached.
    fn touch(&self, scratch: &mut Scratch, v: u32, stamp: u64) {
        let n = self.graph.states.len();
        if scratch.stamp.len() < n {
            scratch.stamp.resize(n, 0);
            scratch.g.resize(n, f64::INFINITY);
            scratch.parent.resize(n, NO_EDGE);
            scratch.closed.resize(n, false);
        }
        let v = v as usize;
        if scratch.stamp[v] != stamp {
            scratch.stamp[v] = stamp;
            scratch.g[v] = f64::INFINITY;
            scratch.parent[v] = NO_EDGE;
            scratch.closed[v] = false;
        }
    }
}
