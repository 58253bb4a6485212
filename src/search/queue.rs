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
/// All of them pop entries in the same order, so they give the same result; they differ in
/// speed. `benches/search.rs` measures them against each other on large grids.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum QueueKind {
    /// The fastest queue the search allows: [`Radix`](QueueKind::Radix) when keys never
    /// decrease (Dijkstra, and unweighted A\* with a consistent heuristic), otherwise
    /// [`BinaryHeap`](QueueKind::BinaryHeap).
    #[default]
    Auto,
    /// A radix heap with lazy deletion (Ahuja, Mehlhorn, Orlin, Tarjan 1990), in base 64: pushes
    /// append to a bucket chosen by the first digit in which the key differs from the last key
    /// popped, so most work is sequential memory access. It needs keys that never drop below the
    /// last one popped: Dijkstra, and unweighted A\* with a consistent heuristic
    /// ([`SearchError::QueueNeedsMonotoneKeys`](super::SearchError::QueueNeedsMonotoneKeys)
    /// otherwise).
    Radix,
    /// `std::collections::BinaryHeap` with lazy deletion: an improved state is pushed again and
    /// its outdated entries are skipped when popped (counted in
    /// [`Stats::stale_pops`](super::Stats::stale_pops)).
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

/// A key with a 64-bit integer primary part, which the radix heap buckets by; keys order by the
/// primary part first.
pub(crate) trait RadixKey: Ord + Copy {
    /// The primary part.
    fn primary(&self) -> u64;
}

impl RadixKey for u64 {
    #[inline]
    fn primary(&self) -> u64 {
        *self
    }
}

/// A 64-bit primary key in two halves, then a 32-bit secondary one: 12 bytes aligned to 4, so
/// that a queue entry with its slot takes 16 bytes.
impl RadixKey for [u32; 3] {
    #[inline]
    fn primary(&self) -> u64 {
        u64::from(self[0]) << 32 | u64::from(self[1])
    }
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

/// [`QueueKind::DecreaseKey`]: one entry per slot, whose priority a push replaces.
pub(crate) struct DecreaseKeyQueue<K: Ord>(PriorityQueue<Slot, Reverse<(K, Slot)>, FxBuildHasher>);

impl<K: Ord + Copy> Frontier<K> for DecreaseKeyQueue<K> {
    fn new() -> Self {
        Self(PriorityQueue::with_hasher(FxBuildHasher))
    }

    #[inline]
    fn push(&mut self, slot: Slot, key: K) {
        // Replace, never keep, an existing priority: searches push only when `g` improves, and an
        // improvement below the resolution of `f` makes the A* key `(f, !g)` look larger.
        self.0.push(slot, Reverse((key, slot)));
    }

    #[inline]
    fn pop(&mut self) -> Option<(Slot, K)> {
        self.0.pop().map(|(slot, Reverse((key, _)))| (slot, key))
    }
}

/// [`QueueKind::Radix`]: a radix heap in base 64.
///
/// Invariant: every entry's primary key, raised to `last` if below it, is at least `last`.
/// Entries whose (raised) primary key equals `last` are in `top`, ordered by their whole key and
/// slot. Any other key differs from `last` first in some base-64 digit, at `level`, where the
/// key's digit `d` is the larger; the entry is in `buckets[64 * level + d]`. Every key of a bucket
/// is smaller than every key of a higher bucket, so the lowest non-empty bucket holds the next
/// entries: when `top` runs dry, `last` becomes that bucket's smallest key and its entries move
/// to `top` or to lower buckets. An entry moves at most 11 times. Keys below `last`, from a
/// rounding error of a consistent heuristic, go to `top` and are popped next.
///
/// Base 64 measured fastest on the benchmark grids: 2-D Dijkstra took 1.12× as long in base 2
/// (the classic radix heap), 1.05× in base 16 and 1.08× in base 256.
pub(crate) struct RadixHeap<K> {
    last: u64,
    top: BinaryHeap<Entry<K>>,
    buckets: Vec<Vec<Entry<K>>>,
    /// Bit `b % 64` of word `b / 64` is set iff `buckets[b]` is not empty.
    filled: [u64; FILLED_WORDS],
}

/// Bits per digit: base 64.
const DIGIT_BITS: u32 = 6;
/// Buckets: one per value of each digit of a 64-bit key; the top digit (level 10) has 4 bits.
const BUCKETS: usize = ((63 / DIGIT_BITS as usize) << DIGIT_BITS) + (1 << (64 % DIGIT_BITS));
const FILLED_WORDS: usize = BUCKETS.div_ceil(64);

impl<K: RadixKey> RadixHeap<K> {
    #[expect(
        clippy::inline_always,
        reason = "called per entry in the re-filing loop of `pop`; measured faster inlined"
    )]
    #[inline(always)]
    fn file(&mut self, entry: Entry<K>) {
        let primary = entry.key.primary().max(self.last);
        if primary == self.last {
            self.top.push(entry);
        } else {
            let level = (primary ^ self.last).ilog2() / DIGIT_BITS;
            let digit = (primary >> (DIGIT_BITS * level)) & ((1 << DIGIT_BITS) - 1);
            let bucket = ((level << DIGIT_BITS) as usize) + digit as usize;
            self.buckets[bucket].push(entry);
            self.filled[bucket / 64] |= 1 << (bucket % 64);
        }
    }

    /// The lowest non-empty bucket.
    #[inline]
    fn lowest_bucket(&self) -> Option<usize> {
        self.filled
            .iter()
            .position(|&word| word != 0)
            .map(|word| 64 * word + self.filled[word].trailing_zeros() as usize)
    }
}

impl<K: RadixKey> Frontier<K> for RadixHeap<K> {
    fn new() -> Self {
        Self {
            last: 0,
            top: BinaryHeap::new(),
            buckets: (0..BUCKETS).map(|_| Vec::new()).collect(),
            filled: [0; FILLED_WORDS],
        }
    }

    #[expect(
        clippy::inline_always,
        reason = "the searches push once per improvement; measured faster inlined"
    )]
    #[inline(always)]
    fn push(&mut self, slot: Slot, key: K) {
        self.file(Entry { key, slot });
    }

    #[inline]
    fn pop(&mut self) -> Option<(Slot, K)> {
        if self.top.is_empty() {
            let bucket = self.lowest_bucket()?;
            self.filled[bucket / 64] &= !(1 << (bucket % 64));
            let mut entries = std::mem::take(&mut self.buckets[bucket]);
            // Every key in a bucket is above `last`.
            self.last = entries
                .iter()
                .map(|e| e.key.primary())
                .min()
                .unwrap_or(self.last);
            if let [only] = entries[..] {
                // The common case on continuous costs: no tie, nothing to file.
                entries.clear();
                self.buckets[bucket] = entries;
                return Some((only.slot, only.key));
            }
            for entry in entries.drain(..) {
                self.file(entry);
            }
            // Every entry moved to a lower bucket or to `top`; keep this one's allocation.
            debug_assert!(self.buckets[bucket].is_empty());
            self.buckets[bucket] = entries;
        }
        self.top.pop().map(|entry| (entry.slot, entry.key))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The key of primary `primary` and secondary `tie`.
    fn key(primary: u64, tie: u32) -> [u32; 3] {
        [(primary >> 32) as u32, primary as u32, tie]
    }

    /// Replays `ops` on `queue`: each `Some((increment, tie, slot))` pushes `slot` with the last
    /// popped primary key plus `increment`, each `None` pops; returns the pops.
    fn replay<Q: Frontier<[u32; 3]>>(
        mut queue: Q,
        ops: &[Option<(u64, u32, Slot)>],
    ) -> Vec<(Slot, [u32; 3])> {
        let mut last = 0u64;
        let mut popped = Vec::new();
        for op in ops {
            match *op {
                Some((increment, tie, slot)) => {
                    queue.push(slot, key(last.saturating_add(increment), tie));
                }
                None => {
                    if let Some(entry) = queue.pop() {
                        last = entry.1.primary();
                        popped.push(entry);
                    }
                }
            }
        }
        while let Some(entry) = queue.pop() {
            popped.push(entry);
        }
        popped
    }

    proptest! {
        /// With keys that never drop below the last pop, the radix heap pops exactly what the
        /// binary heap pops, ties included.
        #[test]
        fn radix_heap_pops_like_binary_heap(
            ops in proptest::collection::vec(
                proptest::option::weighted(
                    0.6,
                    (prop_oneof![0u64..16, 0u64..1 << 40, 0u64..1 << 62], 0u32..4, 0u32..50),
                ),
                0..400,
            ),
        ) {
            let heap = replay(LazyHeap::new(), &ops);
            let radix = replay(RadixHeap::new(), &ops);
            prop_assert_eq!(heap, radix);
        }
    }

    #[test]
    fn radix_heap_raises_keys_below_the_last_pop() {
        let mut queue = RadixHeap::new();
        queue.push(0, 10u64);
        queue.push(1, 20);
        assert_eq!(queue.pop(), Some((0, 10)));
        // A key one below the last pop, as a rounding error could make: still popped, first.
        queue.push(2, 9);
        assert_eq!(queue.pop(), Some((2, 9)));
        assert_eq!(queue.pop(), Some((1, 20)));
        assert_eq!(queue.pop(), None);
    }

    #[test]
    fn float_keys_order_as_numbers() {
        let values = [
            0.0,
            1e-300,
            0.5,
            1.0,
            1.0 + f64::EPSILON,
            3.5,
            1e300,
            f64::INFINITY,
        ];
        for pair in values.windows(2) {
            assert!(
                key_of(pair[0]) < key_of(pair[1]),
                "{} < {}",
                pair[0],
                pair[1]
            );
        }
    }
}
