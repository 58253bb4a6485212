//! Growing the tree: queueing vertices, extending them within the lookahead, evaluating the
//! best path's edges.

use std::cmp::Reverse;
use std::time::Instant;

use super::{EdgeRecord, Evaluation, Lazy, Link, NO_EDGE, NONE, Queue, Run, Vertex};
use crate::search::queue::key_of;
use crate::search::run::{Budget, estimate, evaluate, extended};
use crate::search::store::{Slot, Store};
use crate::search::{Goal, Heuristic, Lattice, Metric, SearchError};

impl<L, M, H, G> Run<'_, L, M, H, G>
where
    L: Lattice,
    M: Metric<L::State, L::Edge>,
    H: Heuristic<L::State>,
    G: Goal<L::State>,
{
    /// Queues a tree vertex that is not expanded: on the frontier if it is a goal or has used
    /// its whole lookahead, else to be extended.
    pub(super) fn place<St: Store<L, Vertex>>(
        &self,
        store: &mut St,
        lazy: &mut Lazy<L::State, L::Edge>,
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
    pub(super) fn extend<St: Store<L, Vertex>>(
        &mut self,
        store: &mut St,
        lazy: &mut Lazy<L::State, L::Edge>,
        budget: &Budget,
    ) -> Result<(), SearchError<L::State>> {
        let mut successors = std::mem::take(&mut lazy.successors);
        let grown = self.grow(store, lazy, budget, &mut successors);
        lazy.successors = successors;
        grown
    }

    /// [`Self::extend`]'s loop, listing successors into `successors`.
    fn grow<St: Store<L, Vertex>>(
        &mut self,
        store: &mut St,
        lazy: &mut Lazy<L::State, L::Edge>,
        budget: &Budget,
        successors: &mut Vec<(L::State, L::Edge)>,
    ) -> Result<(), SearchError<L::State>> {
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
            lazy.stats.lazy.reexpanded += u64::from(!record);
            successors.clear();
            self.lattice.successors(&state, successors);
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
                let v = self.successor_slot(store, &state, next)?;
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
                            cost: Evaluation::unevaluated(estimate),
                        },
                    );
                }
                let out = lazy.edges[id as usize];
                if out.to != v {
                    return Err(changed());
                }
                let Some((weight, evaluated)) = out.weight() else {
                    // A blocked edge that was evaluated answers from the record.
                    lazy.stats.lazy.cache_hits += u64::from(out.estimate.is_finite());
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
                let mut cut = std::mem::take(&mut lazy.below);
                cut.clear();
                if target.in_tree {
                    // A cheaper lazy path to a tree vertex: its descendants' costs are stale and
                    // can only fall, so they are cut, re-attached and expanded again.
                    lazy.stats.reopened += u64::from(target.expanded);
                    Self::cut(store, v, false, &mut cut);
                }
                Self::attach(store, v, u, id, weight, evaluated);
                self.place(store, lazy, v);
                if cut.len() > 1 {
                    lazy.stats.lazy.rewired += cut.len() as u64 - 1;
                    self.repair(store, lazy, &cut[1..]);
                }
                lazy.below = cut;
            }
        }
    }

    /// The slot of `next`, a successor of `from`.
    fn successor_slot<St: Store<L, Vertex>>(
        &self,
        store: &mut St,
        from: &L::State,
        next: &L::State,
    ) -> Result<Slot, SearchError<L::State>> {
        store
            .slot(self.lattice, next)
            .ok_or_else(|| SearchError::UnindexedSuccessor {
                from: from.clone(),
                to: next.clone(),
            })
    }

    /// The metric's estimate of an edge, checked: finite and non-negative, or infinite for an
    /// edge known to be blocked.
    pub(super) fn edge_estimate(
        &self,
        lazy: &mut Lazy<L::State, L::Edge>,
        (from, to, edge): (&L::State, &L::State, L::Edge),
        budget: &Budget,
    ) -> Result<f64, SearchError<L::State>> {
        let estimate = self.metric.estimate(from, to, edge);
        if estimate >= 0.0 && !estimate.is_nan() {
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
    pub(super) fn record_edge<St: Store<L, Vertex>>(
        store: &mut St,
        lazy: &mut Lazy<L::State, L::Edge>,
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
    pub(super) fn evaluate_path<St: Store<L, Vertex>>(
        &mut self,
        store: &mut St,
        lazy: &mut Lazy<L::State, L::Edge>,
        budget: &Budget,
        x: Slot,
    ) -> Result<(), SearchError<L::State>> {
        let mut unevaluated = std::mem::take(&mut lazy.unevaluated);
        unevaluated.clear();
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
        lazy.unevaluated = unevaluated;
        Ok(())
    }
}
