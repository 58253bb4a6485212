//! Keeping the tree right after an evaluation: budgets updated when an edge cost its estimate,
//! subtrees cut and re-attached when it did not.

use std::cmp::Reverse;

use super::{Lazy, NO_EDGE, Queue, RepairHeap, Run, Vertex};
use crate::search::queue::key_of;
use crate::search::store::{Slot, Store};
use crate::search::{Goal, Heuristic, Lattice, Metric};

impl<L, M, H, G> Run<'_, L, M, H, G>
where
    L: Lattice,
    M: Metric<L::State, L::Edge>,
    H: Heuristic<L::State>,
    G: Goal<L::State>,
{
    /// The edge into `v` cost its estimate: one unevaluated edge fewer on every path below it.
    pub(super) fn update<St: Store<L, Vertex>>(
        &self,
        store: &mut St,
        lazy: &mut Lazy<L::State, L::Edge>,
        v: Slot,
    ) {
        let mut below = std::mem::take(&mut lazy.below);
        Self::subtree(store, v, &mut below);
        for &w in &below {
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
        lazy.below = below;
    }

    /// The edge into `v` costs other than its estimate (or is blocked): cut `v`'s subtree and
    /// repair it. If the edge `rises` (costs more or is blocked), costs in the cut can only
    /// rise, so its expanded vertices may stay expanded; costs that fall must be passed on by
    /// expanding again.
    pub(super) fn rewire<St: Store<L, Vertex>>(
        &self,
        store: &mut St,
        lazy: &mut Lazy<L::State, L::Edge>,
        v: Slot,
        rises: bool,
    ) {
        let mut cut = std::mem::take(&mut lazy.below);
        Self::cut(store, v, rises, &mut cut);
        lazy.stats.lazy.rewired += cut.len() as u64;
        self.repair(store, lazy, &cut);
        lazy.below = cut;
    }

    /// Re-attaches the vertices of `cut` (all out of the tree) in order of their new cost, as a
    /// Dijkstra search within the cut would: each to its cheapest parent among the expanded tree
    /// vertices, through a recorded edge (an evaluated one at its cost). A cut vertex whose
    /// `expanded` flag is still set was expanded before the cut: it stays expanded if its new
    /// path leaves it lookahead, and then offers its edges to the rest of the cut; every other
    /// vertex is queued. A vertex that finds no parent waits for the search to reach it again.
    pub(super) fn repair<St: Store<L, Vertex>>(
        &self,
        store: &mut St,
        lazy: &mut Lazy<L::State, L::Edge>,
        cut: &[Slot],
    ) {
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
                lazy.stats.lazy.kept_expanded += 1;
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
    pub(super) fn offer<St: Store<L, Vertex>>(
        store: &mut St,
        heap: &mut RepairHeap,
        lazy: &mut Lazy<L::State, L::Edge>,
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
}
