//! Tree and queue upkeep: popping valid queue tops, attaching, detaching and cutting subtrees.

use std::cmp::Reverse;

use super::{Heap, NONE, Queue, Run, Vertex};
use crate::search::store::{Slot, Store};
use crate::search::{Lattice, Stats};

/// Tree and queue upkeep.
impl<L: Lattice, M, H, G> Run<'_, L, M, H, G> {
    /// Pops the valid top of `heap` (whose entries are in `queue`), marking it unqueued.
    pub(super) fn pop<St: Store<L, Vertex>>(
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
    pub(super) fn peek<St: Store<L, Vertex>>(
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
    pub(super) fn attach<St: Store<L, Vertex>>(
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
    pub(super) fn detach<St: Store<L, Vertex>>(store: &mut St, v: Slot) {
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

    /// Fills `out` with `v` and its descendants, `v` first, parents before children.
    pub(super) fn subtree<St: Store<L, Vertex>>(store: &mut St, v: Slot, out: &mut Vec<Slot>) {
        out.clear();
        out.push(v);
        let mut i = 0;
        while i < out.len() {
            let mut child = store.record(out[i]).first_child;
            while child != NONE {
                out.push(child);
                child = store.record(child).next_sibling;
            }
            i += 1;
        }
    }

    /// Cuts `v` and its subtree out of the tree and their queues, and fills `cut` with them,
    /// `v` first, parents before children. Where the cut's costs can only rise, `keep_expanded`
    /// leaves their `expanded` flags for the repair to read; else they are cleared (each must be
    /// expanded again).
    pub(super) fn cut<St: Store<L, Vertex>>(
        store: &mut St,
        v: Slot,
        keep_expanded: bool,
        cut: &mut Vec<Slot>,
    ) {
        Self::detach(store, v);
        Self::subtree(store, v, cut);
        for &w in cut.iter() {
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
    }
}
