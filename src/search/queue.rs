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
/// All of them but [`Buckets`](QueueKind::Buckets) pop entries in the same order, so they give
/// the same result; they differ in speed. `benches/search.rs` measures them against each other
/// on large grids.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum QueueKind {
    /// The fastest queue the search allows: [`Buckets`](QueueKind::Buckets) for Dijkstra on a
    /// metric with a positive [`min_cost`](super::Metric::min_cost), else
    /// [`Radix`](QueueKind::Radix) when keys never decrease (Dijkstra, and unweighted A\* with a
    /// consistent heuristic), else [`BinaryHeap`](QueueKind::BinaryHeap).
    #[default]
    Auto,
    /// Dinitz's bucket queue, for Dijkstra on a metric whose every edge costs at least a known
    /// [`min_cost`](super::Metric::min_cost) `δ > 0` (a normal number, not a subnormal one), and
    /// whose costs do not depend on the route. Costs are cut into bands `δ / 2` wide, popped band
    /// by band, each band in last-in first-out order: a state popped has its final cost all the
    /// same, since no path through another state of its band can be cheaper. On the benchmark
    /// grids Dijkstra took 0.78–0.88× the time it takes on the radix heap
    /// (`cargo bench --bench search`).
    ///
    /// The costs found are those of the exact order, bit for bit, and of several goals the
    /// cheapest is returned (the lowest slot among equally cheap ones). Only where two paths
    /// to a state cost exactly the same can the parent, and so the path, differ from the other
    /// queues'. Asked for elsewhere, it gives
    /// [`SearchError::QueueNeedsMinimumCost`](super::SearchError::QueueNeedsMinimumCost).
    ///
    /// References: R. B. Dial, "Algorithm 360: shortest-path forest with topological ordering",
    /// *Communications of the ACM* 12 (1969); E. A. Dinic, "Economical algorithms for finding
    /// shortest paths in a network", *Transportation Modeling Systems* (1978).
    Buckets,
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

/// The key of the best-first searches ordered by `f`: `f` (in two halves), then the larger `g`
/// first, compared on its leading 32 bits (about six significant digits), so that an entry with
/// its slot takes 16 bytes.
pub(crate) type FKey = [u32; 3];

/// The [`FKey`] of a state with priority `f` and cost so far `g`; the same bits for the same
/// values, so that a popped entry is current iff its key is the key of the state's record.
#[inline]
pub(crate) fn f_key(f: f64, g: f64) -> FKey {
    let f = key_of(f);
    [(f >> 32) as u32, f as u32, !((key_of(g) >> 32) as u32)]
}

/// A key with a 64-bit integer primary part, which the radix heap buckets by; keys order by the
/// primary part first. The primary part is the bit pattern ([`key_of`]) of a cost.
pub(crate) trait RadixKey: Ord + Copy {
    /// The primary part.
    fn primary(&self) -> u64;

    /// The cost whose bit pattern is the primary part.
    #[inline]
    fn cost(&self) -> f64 {
        f64::from_bits(self.primary())
    }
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

/// Dijkstra's key: the bit pattern of a cost `g` (in two halves, so that an entry with its slot
/// takes 16 bytes), and the slot it was reached from. The parent rides along in what would
/// otherwise be padding and takes no part in the order: Dijkstra records it when the entry is
/// popped, so the per-state record it reads on every edge holds `g` alone.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CostFrom {
    cost: [u32; 2],
    /// The slot the cost was reached from.
    pub(crate) parent: Slot,
}

impl CostFrom {
    /// The key of cost `g` reached from `parent`.
    #[inline]
    pub(crate) fn new(g: f64, parent: Slot) -> Self {
        let bits = key_of(g);
        Self {
            cost: [(bits >> 32) as u32, bits as u32],
            parent,
        }
    }
}

impl PartialEq for CostFrom {
    #[inline]
    fn eq(&self, other: &Self) -> bool {
        self.cost == other.cost
    }
}

impl Eq for CostFrom {}

impl Ord for CostFrom {
    #[inline]
    fn cmp(&self, other: &Self) -> Ordering {
        self.cost.cmp(&other.cost)
    }
}

impl PartialOrd for CostFrom {
    #[inline]
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl RadixKey for CostFrom {
    #[inline]
    fn primary(&self) -> u64 {
        u64::from(self.cost[0]) << 32 | u64::from(self.cost[1])
    }
}

/// A min-priority queue of slots.
pub(crate) trait Frontier<K> {
    /// Whether [`pop`](Frontier::pop) returns entries in exact `(key, slot)` order. The bucket
    /// queue only orders them by bands of keys.
    const EXACT: bool = true;
    /// Queues `slot` with `key`; a queue with decrease-key replaces the slot's larger key.
    fn push(&mut self, slot: Slot, key: K);
    /// Removes the entry with the smallest `(key, slot)` (for the bucket queue: an entry of the
    /// lowest band).
    ///
    /// Entries of slots that `done` reports (expanded states, whose every queued entry is stale)
    /// may be dropped on the way, counted in `dropped`, instead of being returned for the caller
    /// to skip. The radix and bucket queues drop them when they re-file a bucket, sparing moves
    /// down the levels: 45 % of A\*'s entries on the 2-D benchmark grid are stale.
    fn pop(&mut self, done: impl FnMut(Slot) -> bool, dropped: &mut u64) -> Option<(Slot, K)>;
    /// For a queue that is not [`EXACT`](Frontier::EXACT): removes another entry of the band of
    /// the last pop, if one is left.
    fn pop_same_band(&mut self) -> Option<(Slot, K)> {
        None
    }
}

/// A queue kept between searches (in a [`SearchSpace`](super::SearchSpace)): emptied, its
/// allocations kept.
pub(crate) trait Reusable {
    /// Removes every entry.
    fn clear(&mut self);
}

impl<K, Q: Frontier<K>> Frontier<K> for &mut Q {
    const EXACT: bool = Q::EXACT;
    #[inline]
    fn push(&mut self, slot: Slot, key: K) {
        (**self).push(slot, key);
    }
    #[inline]
    fn pop(&mut self, done: impl FnMut(Slot) -> bool, dropped: &mut u64) -> Option<(Slot, K)> {
        (**self).pop(done, dropped)
    }
    #[inline]
    fn pop_same_band(&mut self) -> Option<(Slot, K)> {
        (**self).pop_same_band()
    }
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

impl<K: Ord> LazyHeap<K> {
    pub(crate) fn new() -> Self {
        Self(BinaryHeap::new())
    }
}

impl<K: Copy> LazyHeap<K> {
    /// The entry [`pop`](Frontier::pop) would return next, left in place.
    #[inline]
    pub(crate) fn peek(&self) -> Option<(Slot, K)> {
        self.0.peek().map(|entry| (entry.slot, entry.key))
    }

    /// The number of entries, stale ones included.
    #[inline]
    pub(crate) fn len(&self) -> usize {
        self.0.len()
    }
}

impl<K> Reusable for LazyHeap<K> {
    fn clear(&mut self) {
        self.0.clear();
    }
}

impl<K: Ord + Copy> Frontier<K> for LazyHeap<K> {
    #[inline]
    fn push(&mut self, slot: Slot, key: K) {
        self.0.push(Entry { key, slot });
    }

    #[inline]
    fn pop(&mut self, _: impl FnMut(Slot) -> bool, _: &mut u64) -> Option<(Slot, K)> {
        self.0.pop().map(|entry| (entry.slot, entry.key))
    }
}

/// [`QueueKind::DecreaseKey`]: one entry per slot, whose priority a push replaces.
pub(crate) struct DecreaseKeyQueue<K: Ord>(PriorityQueue<Slot, Reverse<(K, Slot)>, FxBuildHasher>);

impl<K: Ord> DecreaseKeyQueue<K> {
    pub(crate) fn new() -> Self {
        Self(PriorityQueue::with_hasher(FxBuildHasher))
    }
}

impl<K: Ord> Reusable for DecreaseKeyQueue<K> {
    fn clear(&mut self) {
        self.0.clear();
    }
}

impl<K: Ord + Copy> Frontier<K> for DecreaseKeyQueue<K> {
    #[inline]
    fn push(&mut self, slot: Slot, key: K) {
        // Replace, never keep, an existing priority: searches push only when `g` improves, and an
        // improvement below the resolution of `f` makes the A* key `(f, !g)` look larger.
        self.0.push(slot, Reverse((key, slot)));
    }

    #[inline]
    fn pop(&mut self, _: impl FnMut(Slot) -> bool, _: &mut u64) -> Option<(Slot, K)> {
        self.0.pop().map(|(slot, Reverse((key, _)))| (slot, key))
    }
}

/// The buckets of a radix heap in base 64, over 64-bit integer keys ("primary" keys).
///
/// Invariant: every filed key is above `last`, and differs from it first in some base-64 digit,
/// at `level`, where the key's digit `d` is the larger; the entry is in `buckets[64 * level + d]`.
/// Every key of a bucket is smaller than every key of a higher bucket, so the lowest non-empty
/// bucket holds the next entries. The entries of a level-0 bucket all have the same key.
struct RadixBuckets<E> {
    last: u64,
    buckets: Vec<Vec<E>>,
    /// Bit `b % 64` of word `b / 64` is set iff `buckets[b]` is not empty.
    filled: [u64; FILLED_WORDS],
}

/// Bits per digit: base 64.
const DIGIT_BITS: u32 = 6;
/// Buckets: one per value of each digit of a 64-bit key; the top digit (level 10) has 4 bits.
const BUCKETS: usize = ((63 / DIGIT_BITS as usize) << DIGIT_BITS) + (1 << (64 % DIGIT_BITS));
const FILLED_WORDS: usize = BUCKETS.div_ceil(64);
/// The buckets of level 0, whose entries share one key.
const LEVEL_0: usize = 1 << DIGIT_BITS;

impl<E> RadixBuckets<E> {
    fn new() -> Self {
        Self {
            last: 0,
            buckets: (0..BUCKETS).map(|_| Vec::new()).collect(),
            filled: [0; FILLED_WORDS],
        }
    }

    /// Empties every bucket, keeping its allocation.
    fn clear(&mut self) {
        // Only the filled buckets: a short search leaves a few of the 656.
        for (word, bits) in self.filled.iter_mut().enumerate() {
            while *bits != 0 {
                let bucket = 64 * word + bits.trailing_zeros() as usize;
                self.buckets[bucket].clear();
                *bits &= *bits - 1;
            }
        }
        self.last = 0;
    }

    /// Files `entry` under `primary`, which must be above `last`.
    #[expect(
        clippy::inline_always,
        reason = "called per entry in the re-filing loops of the pops; measured faster inlined"
    )]
    #[inline(always)]
    fn file(&mut self, primary: u64, entry: E) {
        debug_assert!(primary > self.last);
        let level = (primary ^ self.last).ilog2() / DIGIT_BITS;
        let digit = (primary >> (DIGIT_BITS * level)) & ((1 << DIGIT_BITS) - 1);
        let bucket = ((level << DIGIT_BITS) as usize) + digit as usize;
        self.buckets[bucket].push(entry);
        self.filled[bucket / 64] |= 1 << (bucket % 64);
    }

    /// Empties the lowest non-empty bucket: its number and its entries, whose allocation
    /// [`restore`](Self::restore) gives back.
    #[inline]
    fn take_lowest(&mut self) -> Option<(usize, Vec<E>)> {
        let word = self.filled.iter().position(|&word| word != 0)?;
        let bucket = 64 * word + self.filled[word].trailing_zeros() as usize;
        self.filled[word] &= !(1 << (bucket % 64));
        Some((bucket, std::mem::take(&mut self.buckets[bucket])))
    }

    /// Gives an emptied bucket its allocation back.
    #[inline]
    fn restore(&mut self, bucket: usize, mut entries: Vec<E>) {
        debug_assert!(self.buckets[bucket].is_empty());
        entries.clear();
        self.buckets[bucket] = entries;
    }
}

/// [`QueueKind::Radix`]: a radix heap in base 64 over the keys' primary parts.
///
/// Entries whose primary key, raised to `last` if below it, equals `last` wait in `top`, ordered
/// by their whole key and slot; the others are in the buckets. When `top` runs dry, `last`
/// becomes the smallest key of the lowest bucket and its entries move to `top` or to lower
/// buckets, so an entry moves at most 11 times. Keys below `last`, from a rounding error of a
/// consistent heuristic, go to `top` and are popped next.
///
/// Base 64 measured fastest on the benchmark grids: 2-D Dijkstra took 1.12× as long in base 2
/// (the classic radix heap), 1.05× in base 16 and 1.08× in base 256.
pub(crate) struct RadixHeap<K> {
    top: BinaryHeap<Entry<K>>,
    radix: RadixBuckets<Entry<K>>,
}

impl<K: RadixKey> RadixHeap<K> {
    pub(crate) fn new() -> Self {
        Self {
            top: BinaryHeap::new(),
            radix: RadixBuckets::new(),
        }
    }

    #[expect(
        clippy::inline_always,
        reason = "called per entry in the re-filing loop of `pop`; measured faster inlined"
    )]
    #[inline(always)]
    fn file(&mut self, entry: Entry<K>) {
        let primary = entry.key.primary();
        if primary <= self.radix.last {
            self.top.push(entry);
        } else {
            self.radix.file(primary, entry);
        }
    }
}

impl<K> Reusable for RadixHeap<K> {
    fn clear(&mut self) {
        self.top.clear();
        self.radix.clear();
    }
}

impl<K: RadixKey> Frontier<K> for RadixHeap<K> {
    #[expect(
        clippy::inline_always,
        reason = "the searches push once per improvement; measured faster inlined"
    )]
    #[inline(always)]
    fn push(&mut self, slot: Slot, key: K) {
        self.file(Entry { key, slot });
    }

    #[inline]
    fn pop(&mut self, mut done: impl FnMut(Slot) -> bool, dropped: &mut u64) -> Option<(Slot, K)> {
        while self.top.is_empty() {
            let (bucket, mut entries) = self.radix.take_lowest()?;
            // Every key in a bucket is above `last`.
            self.radix.last = entries
                .iter()
                .map(|e| e.key.primary())
                .min()
                .unwrap_or(self.radix.last);
            if let [only] = entries[..] {
                // The common case on continuous costs: no tie, nothing to file.
                self.radix.restore(bucket, entries);
                return Some((only.slot, only.key));
            }
            refile(&mut entries, &mut done, dropped, |entry| self.file(entry));
            self.radix.restore(bucket, entries);
        }
        self.top.pop().map(|entry| (entry.slot, entry.key))
    }
}

/// Files each of `entries` with `file`, except those of slots `done` reports, which it counts in
/// `dropped`.
#[inline]
fn refile<K>(
    entries: &mut Vec<Entry<K>>,
    done: &mut impl FnMut(Slot) -> bool,
    dropped: &mut u64,
    mut file: impl FnMut(Entry<K>),
) {
    for entry in entries.drain(..) {
        if done(entry.slot) {
            *dropped += 1;
        } else {
            file(entry);
        }
    }
}

/// [`QueueKind::Buckets`]: Dinitz's bucket queue for Dijkstra, on the buckets of a radix heap.
///
/// Costs are cut into bands of width `w`, at most half the smallest edge cost, and the queue
/// pops band after band, each in last-in first-out order. That is enough for Dijkstra: a state
/// popped from a band has its final cost, because a cheaper path would come through another
/// state of the band by an edge costing at least `2w`, more than the band is wide. The band
/// index is the primary key of a radix heap, whose level-0 buckets hold one band each and
/// become the top in one swap instead of being re-filed entry by entry.
///
/// The entries of one band come out newest first: a bucket keeps the order of its pushes, and
/// two entries of one band are always filed to the same bucket. So a state's first pop is its
/// newest entry, which is its cheapest, as with the exact queues.
///
/// Above `2^40` bands (costs past `2^40 w`) each distinct cost is its own band, so that the
/// rounding of `cost / w` never merges costs more than `w` apart.
pub(crate) struct BucketQueue<K> {
    /// The entries of the band being popped, newest last.
    top: Vec<Entry<K>>,
    radix: RadixBuckets<Entry<K>>,
    /// `1 / w`.
    bands_per_unit: f64,
    /// `2^40 w`: where bands stop.
    banded_below: f64,
}

/// The number of bands before each cost is a band of its own.
const BANDS: u64 = 1 << 40;

impl<K: RadixKey> BucketQueue<K> {
    /// A queue whose bands are `width` wide: positive and finite, and at most half of every edge
    /// cost.
    pub(crate) fn new(width: f64) -> Self {
        debug_assert!(width > 0.0 && width.is_finite());
        Self {
            top: Vec::new(),
            radix: RadixBuckets::new(),
            bands_per_unit: width.recip(),
            banded_below: width * BANDS as f64,
        }
    }

    /// Empties the queue (keeping its allocations) for a search whose bands are `width` wide.
    pub(crate) fn reset(&mut self, width: f64) {
        debug_assert!(width > 0.0 && width.is_finite());
        self.clear();
        self.bands_per_unit = width.recip();
        self.banded_below = width * BANDS as f64;
    }

    /// The band of `cost`: non-decreasing in the cost, and equal for two costs only if they are
    /// less than `w` (plus rounding) apart.
    #[inline]
    fn band(&self, cost: f64) -> u64 {
        if cost < self.banded_below {
            ((cost * self.bands_per_unit) as u64).min(BANDS - 1)
        } else {
            BANDS + (key_of(cost) - key_of(self.banded_below))
        }
    }

    #[expect(
        clippy::inline_always,
        reason = "called per entry in the re-filing loop of `pop`; measured faster inlined"
    )]
    #[inline(always)]
    fn file(&mut self, entry: Entry<K>) {
        let band = self.band(entry.key.cost());
        if band <= self.radix.last {
            // A cost in the band being popped: Dijkstra pushes one only where adding an edge
            // cost leaves a cost unchanged (past 2^52 edge costs), and it is final too.
            self.top.push(entry);
        } else {
            self.radix.file(band, entry);
        }
    }
}

impl<K> Reusable for BucketQueue<K> {
    fn clear(&mut self) {
        self.top.clear();
        self.radix.clear();
    }
}

impl<K: RadixKey> Frontier<K> for BucketQueue<K> {
    const EXACT: bool = false;

    #[expect(
        clippy::inline_always,
        reason = "the searches push once per improvement; measured faster inlined"
    )]
    #[inline(always)]
    fn push(&mut self, slot: Slot, key: K) {
        self.file(Entry { key, slot });
    }

    #[inline]
    fn pop(&mut self, mut done: impl FnMut(Slot) -> bool, dropped: &mut u64) -> Option<(Slot, K)> {
        while self.top.is_empty() {
            let (bucket, mut entries) = self.radix.take_lowest()?;
            if bucket < LEVEL_0 {
                // One band: it becomes the top as it is.
                self.radix.last = self.band(entries[0].key.cost());
                std::mem::swap(&mut self.top, &mut entries);
            } else {
                self.radix.last = entries
                    .iter()
                    .map(|e| self.band(e.key.cost()))
                    .min()
                    .unwrap_or(self.radix.last);
                refile(&mut entries, &mut done, dropped, |entry| self.file(entry));
            }
            self.radix.restore(bucket, entries);
        }
        self.top.pop().map(|entry| (entry.slot, entry.key))
    }

    #[inline]
    fn pop_same_band(&mut self) -> Option<(Slot, K)> {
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
                    if let Some(entry) = queue.pop(|_| false, &mut 0) {
                        last = entry.1.primary();
                        popped.push(entry);
                    }
                }
            }
        }
        while let Some(entry) = queue.pop(|_| false, &mut 0) {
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

    proptest! {
        /// Pushed as Dijkstra pushes (each cost at least `2w` above the last pop's), the bucket
        /// queue pops every entry once, band after band, and of one state's entries in a band
        /// the newest first.
        #[test]
        fn bucket_queue_pops_band_by_band(
            width in prop_oneof![Just(1e-3), Just(0.5), 0.01..10.0f64],
            ops in proptest::collection::vec(
                proptest::option::weighted(0.6, (0.0..8.0f64, 0u32..20)),
                0..400,
            ),
        ) {
            let mut queue = BucketQueue::new(width);
            let mut last = 0.0;
            let mut pushed = Vec::new();
            let mut popped = Vec::new();
            let pop = |queue: &mut BucketQueue<CostFrom>, popped: &mut Vec<_>, last: &mut f64| {
                let entry = queue.pop(|_| false, &mut 0);
                if let Some((_, key)) = entry {
                    popped.push(entry);
                    *last = key.cost();
                }
                entry.is_some()
            };
            for (n, op) in ops.iter().enumerate() {
                match *op {
                    Some((above, slot)) => {
                        let key = CostFrom::new(last + 2.0 * width + above * width, n as Slot);
                        queue.push(slot, key);
                        pushed.push((slot, key));
                    }
                    None => {
                        pop(&mut queue, &mut popped, &mut last);
                    }
                }
            }
            while pop(&mut queue, &mut popped, &mut last) {}
            let popped: Vec<_> = popped.into_iter().flatten().collect();
            let bands: Vec<u64> = popped.iter().map(|(_, k)| queue.band(k.cost())).collect();
            prop_assert!(bands.windows(2).all(|w| w[0] <= w[1]), "{:?}", bands);
            let order = |entries: &[(Slot, CostFrom)]| {
                let mut order: Vec<_> = entries.iter().map(|&(s, k)| (s, k.parent)).collect();
                order.sort_unstable();
                order
            };
            prop_assert_eq!(order(&popped), order(&pushed));
            // The parent field numbers the pushes.
            for (i, a) in popped.iter().enumerate() {
                for b in &popped[i + 1..] {
                    let same_band = queue.band(a.1.cost()) == queue.band(b.1.cost());
                    prop_assert!(!(same_band && a.0 == b.0 && a.1.parent < b.1.parent));
                }
            }
        }

        /// Bands never decrease with the cost, and merge only costs less than a band width
        /// apart (or, past `2^40` bands, only equal costs).
        #[test]
        fn bands_order_and_separate_costs(
            width in prop_oneof![Just(1e-3), Just(1.0), 1e-6..1e6f64],
            scale in prop_oneof![Just(1.0), Just(1e3), Just(2f64.powi(39)), Just(2f64.powi(41))],
            a in 0.0..1.0f64,
            b in 0.0..1.0f64,
        ) {
            let queue = BucketQueue::<u64>::new(width);
            let (low, high) = (a.min(b) * scale * width, a.max(b) * scale * width);
            let (band_low, band_high) = (queue.band(low), queue.band(high));
            prop_assert!(band_low <= band_high);
            if band_low == band_high {
                prop_assert!(
                    high - low < width * (1.0 + 1e-3) || low.to_bits() == high.to_bits(),
                    "{} and {} share band {}",
                    low,
                    high,
                    band_low
                );
            }
        }
    }

    proptest! {
        /// Entries of slots reported done may be dropped (and are counted), never reordered:
        /// the other entries come out as from a queue without the report.
        #[test]
        fn done_entries_are_dropped_and_counted(
            keys in proptest::collection::vec((0u64..1 << 20, 0u32..40), 0..300),
            done_slots in proptest::collection::vec(any::<bool>(), 40),
        ) {
            fn drain<Q: Frontier<u64>>(
                mut queue: Q,
                keys: &[(u64, Slot)],
                done: impl Fn(Slot) -> bool + Copy,
            ) -> (Vec<(Slot, u64)>, u64) {
                for &(key, slot) in keys {
                    queue.push(slot, key);
                }
                let mut dropped = 0;
                let mut popped = Vec::new();
                while let Some(entry) = queue.pop(done, &mut dropped) {
                    popped.push(entry);
                }
                (popped, dropped)
            }
            let done = |slot: Slot| done_slots[slot as usize];
            let (expected, _) = drain(LazyHeap::new(), &keys, |_| false);
            let keys_f: Vec<_> = keys.iter().map(|&(k, s)| (key_of(k as f64), s)).collect();
            let (expected_f, _) = drain(LazyHeap::new(), &keys_f, |_| false);
            let kept = |popped: &[(Slot, u64)]| -> Vec<(Slot, u64)> {
                popped.iter().copied().filter(|&(slot, _)| !done(slot)).collect()
            };
            let total_done = keys.iter().filter(|&&(_, slot)| done(slot)).count() as u64;
            let (popped, dropped) = drain(RadixHeap::new(), &keys, done);
            prop_assert_eq!(kept(&popped), kept(&expected));
            prop_assert_eq!(dropped + (popped.len() - kept(&popped).len()) as u64, total_done);

            // The bucket queue pops band by band: compare as sets.
            let (popped, dropped) = drain(BucketQueue::new(1.0), &keys_f, done);
            let sorted = |mut entries: Vec<(Slot, u64)>| {
                entries.sort_unstable();
                entries
            };
            prop_assert_eq!(sorted(kept(&popped)), sorted(kept(&expected_f)));
            prop_assert_eq!(dropped + (popped.len() - kept(&popped).len()) as u64, total_done);
        }
    }

    #[test]
    fn radix_heap_drops_done_entries_when_it_refiles_them() {
        let mut queue = RadixHeap::new();
        // 64..=127 share a level-1 bucket; 128 has one of its own.
        for key in 64..=128u64 {
            queue.push(key as Slot, key);
        }
        let mut dropped = 0;
        assert_eq!(queue.pop(|slot| slot < 128, &mut dropped), Some((128, 128)));
        assert_eq!(dropped, 64);
    }

    #[test]
    fn radix_heap_raises_keys_below_the_last_pop() {
        let mut queue = RadixHeap::new();
        queue.push(0, 10u64);
        queue.push(1, 20);
        assert_eq!(queue.pop(|_| false, &mut 0), Some((0, 10)));
        // A key one below the last pop, as a rounding error could make: still popped, first.
        queue.push(2, 9);
        assert_eq!(queue.pop(|_| false, &mut 0), Some((2, 9)));
        assert_eq!(queue.pop(|_| false, &mut 0), Some((1, 20)));
        assert_eq!(queue.pop(|_| false, &mut 0), None);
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
