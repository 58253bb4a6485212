//! The priority queues of the best-first searches.
//!
//! Keys are compared as integers: every key is built from non-negative, non-NaN `f64`s, whose
//! bit patterns order exactly as the numbers do.

use std::cmp::{Ordering, Reverse};
use std::collections::BinaryHeap;

use priority_queue::PriorityQueue;
use rustc_hash::FxBuildHasher;

use super::store::Slot;

/// Which priority queue a search uses.
///
/// Both give the same result, pop for pop. `benches/search.rs` measures them against each other
/// on large grids; the faster is the default.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum QueueKind {
    /// `std::collections::BinaryHeap` with lazy deletion: an improved state is pushed again and
    /// its outdated entries are skipped when popped (counted in
    /// [`Stats::stale_pops`](super::Stats::stale_pops)).
    #[default]
    BinaryHeap,
    /// The `priority-queue` crate's `PriorityQueue` with decrease-key: one entry per state, no
    /// stale pops, a hash lookup per push.
    DecreaseKey,
}

/// The order-preserving integer image of a non-negative, non-NaN `f64`.
#[inline]
pub(crate) fn key_of(value: f64) -> u64 {
    debug_assert!(value >= 0.0, "queue keys are non-negative, got {value}");
    value.to_bits()
}

/// A min-priority queue of slots.
pub(crate) trait Frontier<K> {
    /// An empty queue.
    fn new() -> Self;
    /// Queues `slot` with `key`; a queue with decrease-key replaces the slot's larger key.
    fn push(&mut self, slot: Slot, key: K);
    /// Removes the entry with the smallest `(key, slot)`.
    fn pop(&mut self) -> Option<(Slot, K)>;
}

/// A heap entry, ordered so that `BinaryHeap` (a max-heap) pops the smallest `(key, slot)`.
#[derive(Clone, Copy, PartialEq, Eq)]
struct Entry<K> {
    key: K,
    slot: Slot,
}

impl<K: Ord> Ord for Entry<K> {
    #[inline]
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .key
            .cmp(&self.key)
            .then_with(|| other.slot.cmp(&self.slot))
    }
}

impl<K: Ord> PartialOrd for Entry<K> {
    #[inline]
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// [`QueueKind::BinaryHeap`].
pub(crate) struct LazyHeap<K>(BinaryHeap<Entry<K>>);

impl<K: Ord + Copy> Frontier<K> for LazyHeap<K> {
    fn new() -> Self {
        Self(BinaryHeap::new())
    }

    #[inline]
    fn push(&mut self, slot: Slot, key: K) {
        self.0.push(Entry { key, slot });
    }

    #[inline]
    fn pop(&mut self) -> Option<(Slot, K)> {
        self.0.pop().map(|entry| (entry.slot, entry.key))
    }
}

/// [`QueueKind::DecreaseKey`].
pub(crate) struct DecreaseKeyQueue<K: Ord>(PriorityQueue<Slot, Reverse<(K, Slot)>, FxBuildHasher>);

impl<K: Ord + Copy> Frontier<K> for DecreaseKeyQueue<K> {
    fn new() -> Self {
        Self(PriorityQueue::with_hasher(FxBuildHasher))
    }

    #[inline]
    fn push(&mut self, slot: Slot, key: K) {
        self.0.push_increase(slot, Reverse((key, slot)));
    }

    #[inline]
    fn pop(&mut self) -> Option<(Slot, K)> {
        self.0.pop().map(|(slot, Reverse((key, _)))| (slot, key))
    }
}
