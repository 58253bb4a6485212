//! The tree invariants, checked after every step in debug builds.

use super::{Lazy, NONE, Queue, Run, Vertex};
use crate::search::store::{Slot, Store};
use crate::search::{Goal, Heuristic, Lattice, Metric};

impl<L, M, H, G> Run<'_, L, M, H, G>
where
    L: Lattice,
    M: Metric<L::State, L::Edge>,
    H: Heuristic<L::State>,
    G: Goal<L::State>,
{
    /// Debug check of the tree invariants: a tree vertex is either expanded or queued, a vertex
    /// out of the tree neither; budgets count unevaluated edges, stay within the lookahead and
    /// match the queue a vertex is in; `g` is the parent's plus the edge's weight; every edge out
    /// of an expanded vertex is satisfied; the children lists, walked from the start, reach every
    /// tree vertex once, each from its parent (so the tree has no cycle). `O(edges recorded)`.
    pub(super) fn check_tree<St: Store<L, Vertex>>(
        &self,
        store: &mut St,
        lazy: &Lazy<L::State, L::Edge>,
        start: Slot,
    ) {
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
