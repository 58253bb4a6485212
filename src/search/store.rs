//! Per-state records of a search: a dense `Vec` for indexed lattices, a hash map otherwise.

use rustc_hash::{FxBuildHasher, FxHashMap};

use super::{Lattice, SearchError};

/// The slot of a state inside a search: its dense index, or its discovery number.
pub(crate) type Slot = u32;

/// The parent of the start.
pub(crate) const NO_PARENT: Slot = Slot::MAX;

/// Where an algorithm keeps one record per state it has reached.
pub(crate) trait Store<L: Lattice, R: Copy> {
    /// The slot of `state`, given one if it has none yet; `None` if a dense lattice does not
    /// index it, or a hash store has no slot left (2^32 − 2 states).
    fn slot(&mut self, lattice: &L, state: &L::State) -> Option<Slot>;

    /// The record in `slot`.
    fn record(&mut self, slot: Slot) -> &mut R;

    /// The expanded flags, one bit per slot: a bitset rather than a field of the record, so
    /// that skipping an edge into an expanded state reads a bit instead of a 16- or 24-byte
    /// record.
    fn expanded(&mut self) -> &mut Bits;

    /// The state in `slot`.
    fn state(&self, lattice: &L, slot: Slot) -> Result<L::State, SearchError<L::State>>;

    /// A parent for `slot` apart from the record, for a search that writes it before it reads
    /// it: an entry the current search has not written holds anything (Dijkstra's parents of
    /// expanded states, kept out of its 8-byte records).
    fn parent(&mut self, slot: Slot) -> &mut Slot;

    /// Writes to `open` the slot and position of each of `successors` (of `from`) that is worth
    /// relaxing: all of them, or with `skip_expanded` those not expanded yet.
    ///
    /// The filter is branch-free: whether a neighbour is expanded is close to a coin toss on a
    /// grid, and a mispredicted branch per successor cost Dijkstra 40 % of its time on small 3-D
    /// grids (12 % on 100 × 100 × 100).
    fn open_successors<E>(
        &mut self,
        lattice: &L,
        from: &L::State,
        successors: &[(L::State, E)],
        skip_expanded: bool,
        open: &mut Vec<(Slot, u32)>,
    ) -> Result<(), SearchError<L::State>> {
        open.clear();
        open.resize(successors.len(), (0, 0));
        let mut kept = 0;
        for (position, (next, _)) in successors.iter().enumerate() {
            let Some(slot) = self.slot(lattice, next) else {
                return Err(SearchError::UnindexedSuccessor {
                    from: from.clone(),
                    to: next.clone(),
                });
            };
            open[kept] = (slot, position as u32);
            kept += usize::from(!(skip_expanded && self.expanded().contains(slot)));
        }
        open.truncate(kept);
        Ok(())
    }

    /// The states from the start to `last`, following `parent` (of a slot).
    fn trace(
        &mut self,
        lattice: &L,
        last: Slot,
        mut parent: impl FnMut(&mut Self, Slot) -> Slot,
    ) -> Result<Vec<L::State>, SearchError<L::State>> {
        let mut path = Vec::new();
        let mut slot = last;
        while slot != NO_PARENT {
            path.push(self.state(lattice, slot)?);
            slot = parent(self, slot);
        }
        path.reverse();
        Ok(path)
    }
}

/// A growable set of slots.
pub(crate) struct Bits(Vec<u64>);

impl Bits {
    fn with_len(len: usize) -> Self {
        Self(vec![0; len.div_ceil(64)])
    }

    /// Whether `slot` is in the set.
    #[inline]
    pub(crate) fn contains(&self, slot: Slot) -> bool {
        self.0[slot as usize / 64] & (1 << (slot % 64)) != 0
    }

    /// Puts `slot` in the set, or takes it out.
    #[inline]
    pub(crate) fn set(&mut self, slot: Slot, value: bool) {
        let word = &mut self.0[slot as usize / 64];
        if value {
            *word |= 1 << (slot % 64);
        } else {
            *word &= !(1 << (slot % 64));
        }
    }

    /// Makes room for slots below `len`.
    #[inline]
    fn grow(&mut self, len: usize) {
        if len > self.0.len() * 64 {
            self.0.push(0);
        }
    }
}

/// Records in a `Vec` indexed by the lattice's dense index.
pub(crate) struct DenseStore<R> {
    records: Vec<R>,
    expanded: Bits,
    parents: Vec<Slot>,
}

/// The dense index of `state` if the store, of `len` records, has a record for it.
#[inline]
fn dense_index<L: Lattice>(lattice: &L, state: &L::State, len: usize) -> Option<usize> {
    lattice.index_of(state).filter(|&index| index < len)
}

/// The state of a dense store's `slot`.
#[inline]
fn dense_state<L: Lattice>(lattice: &L, slot: Slot) -> Result<L::State, SearchError<L::State>> {
    lattice
        .state_at(slot as usize)
        .ok_or(SearchError::UnindexedState {
            index: slot as usize,
        })
}

/// The entry for `slot` in `parents`, a zeroed allocation of `count` entries made on first use:
/// the system hands out untouched pages, so a search pays for those it writes.
#[inline]
fn dense_parent(parents: &mut Vec<Slot>, count: usize, slot: Slot) -> &mut Slot {
    if parents.is_empty() {
        *parents = vec![0; count];
    }
    &mut parents[slot as usize]
}

/// The dense index count of `lattice`, checked to leave room for [`NO_PARENT`].
fn dense_count<L: Lattice>(lattice: &L) -> Result<usize, SearchError<L::State>> {
    let count = lattice.index_count().unwrap_or(0);
    if count >= NO_PARENT as usize {
        return Err(SearchError::LatticeTooLarge { count });
    }
    Ok(count)
}

impl<R: Copy> DenseStore<R> {
    /// An empty store for a search on `lattice`; `unseen` is the record of an unreached state.
    pub(crate) fn new<L: Lattice>(lattice: &L, unseen: R) -> Result<Self, SearchError<L::State>> {
        let count = dense_count(lattice)?;
        Ok(Self {
            records: vec![unseen; count],
            expanded: Bits::with_len(count),
            parents: Vec::new(),
        })
    }
}

impl<L: Lattice, R: Copy> Store<L, R> for DenseStore<R> {
    #[inline]
    fn slot(&mut self, lattice: &L, state: &L::State) -> Option<Slot> {
        dense_index(lattice, state, self.records.len()).map(|index| index as Slot)
    }

    #[inline]
    fn record(&mut self, slot: Slot) -> &mut R {
        &mut self.records[slot as usize]
    }

    #[inline]
    fn expanded(&mut self) -> &mut Bits {
        &mut self.expanded
    }

    #[inline]
    fn state(&self, lattice: &L, slot: Slot) -> Result<L::State, SearchError<L::State>> {
        dense_state(lattice, slot)
    }

    #[inline]
    fn parent(&mut self, slot: Slot) -> &mut Slot {
        dense_parent(&mut self.parents, self.records.len(), slot)
    }
}

/// Records in discovery order, found through a hash map from states to slots.
pub(crate) struct HashStore<S, R> {
    slots: FxHashMap<S, Slot>,
    states: Vec<S>,
    records: Vec<R>,
    expanded: Bits,
    parents: Vec<Slot>,
    unseen: R,
}

impl<S, R: Copy> HashStore<S, R> {
    /// An empty store; `unseen` is the record of an unreached state.
    pub(crate) fn new(unseen: R) -> Self {
        // Room for a short search from the start: growing from empty rehashes the map five
        // times before it holds 64 states.
        const INITIAL: usize = 64;
        Self {
            slots: FxHashMap::with_capacity_and_hasher(INITIAL, FxBuildHasher),
            states: Vec::with_capacity(INITIAL),
            records: Vec::with_capacity(INITIAL),
            expanded: Bits::with_len(0),
            parents: Vec::new(),
            unseen,
        }
    }
}

impl<L: Lattice, R: Copy> Store<L, R> for HashStore<L::State, R> {
    #[inline]
    fn slot(&mut self, _lattice: &L, state: &L::State) -> Option<Slot> {
        if let Some(&slot) = self.slots.get(state) {
            return Some(slot);
        }
        // Past 2^32 - 2 states the slots would collide with `NO_PARENT`.
        let slot = Slot::try_from(self.states.len())
            .ok()
            .filter(|&slot| slot < NO_PARENT)?;
        self.slots.insert(state.clone(), slot);
        self.states.push(state.clone());
        self.records.push(self.unseen);
        self.expanded.grow(self.records.len());
        Some(slot)
    }

    #[inline]
    fn record(&mut self, slot: Slot) -> &mut R {
        &mut self.records[slot as usize]
    }

    #[inline]
    fn expanded(&mut self) -> &mut Bits {
        &mut self.expanded
    }

    #[inline]
    fn state(&self, _lattice: &L, slot: Slot) -> Result<L::State, SearchError<L::State>> {
        Ok(self.states[slot as usize].clone())
    }

    #[inline]
    fn parent(&mut self, slot: Slot) -> &mut Slot {
        if slot as usize >= self.parents.len() {
            self.parents.resize(self.records.len(), NO_PARENT);
        }
        &mut self.parents[slot as usize]
    }
}

/// The states of a page of a [`PagedStore`]: 2^`PAGE_BITS`, at most 64, so that a page's
/// expanded bits lie in one word.
const PAGE_BITS: u32 = 3;
const PAGE: usize = 1 << PAGE_BITS;
/// One bit per state of a page.
const PAGE_MASK: u64 = u64::MAX >> (64 - PAGE);

/// Records for a lattice with a dense index, in pages of 64 consecutive indices allocated as
/// the search first reaches one of their states: memory and reset time grow with what a search
/// touches, not with the lattice, and the pages a search uses sit together in memory.
///
/// A state's slot is still its dense index, so results (ties included) are those of a
/// [`DenseStore`]. A directory holds, per 64 indices, the offset of their page in `records`;
/// offset 0 is a page that is never handed out, so that a zeroed directory reads as empty.
/// Kept between searches (in a [`SearchSpace`](super::SearchSpace)), [`begin`](Self::begin)
/// empties it in time proportional to the pages the last search used.
pub(crate) struct PagedStore<R> {
    /// Per page of the lattice, the offset of its records, 0 if it has none.
    directory: Vec<u32>,
    /// The directory entry of each page in use, page 0 excepted.
    owners: Vec<u32>,
    records: Vec<R>,
    expanded: Bits,
    parents: Vec<Slot>,
    /// The dense index count of the lattice.
    count: usize,
    unseen: R,
}

impl<R: Copy> PagedStore<R> {
    /// An empty store for searches on `lattice`; `unseen` is the record of an unreached state.
    pub(crate) fn new<L: Lattice>(lattice: &L, unseen: R) -> Result<Self, SearchError<L::State>> {
        let count = dense_count(lattice)?;
        // Page offsets are `u32`, and the pages (page 0 included) may run past `count`.
        if count > u32::MAX as usize - 2 * PAGE {
            return Err(SearchError::LatticeTooLarge { count });
        }
        Ok(Self {
            // Zeroed allocations: the system hands out untouched pages, so a search that reaches
            // few states pays for few.
            directory: vec![0; count.div_ceil(PAGE)],
            owners: Vec::new(),
            records: vec![unseen; PAGE],
            expanded: Bits::with_len(count),
            parents: Vec::new(),
            count,
            unseen,
        })
    }

    /// Whether the store fits `lattice` (it was made for one of as many states).
    pub(crate) fn fits<L: Lattice>(&self, lattice: &L) -> bool {
        lattice.index_count() == Some(self.count)
    }

    /// Starts a new search: gives back every page, keeping the allocations.
    pub(crate) fn begin(&mut self) {
        for &owner in &self.owners {
            self.directory[owner as usize] = 0;
        }
        self.owners.clear();
        self.records.truncate(PAGE);
    }
}

impl<L: Lattice, R: Copy> Store<L, R> for &mut PagedStore<R> {
    #[inline]
    fn slot(&mut self, lattice: &L, state: &L::State) -> Option<Slot> {
        let index = dense_index(lattice, state, self.count)?;
        let page = index >> PAGE_BITS;
        if self.directory[page] == 0 {
            // Fits: `new` leaves room for every page below `count` and page 0.
            self.directory[page] = self.records.len() as u32;
            self.owners.push(page as u32);
            self.records.extend_from_slice(&[self.unseen; PAGE]);
            self.expanded.0[index / 64] &= !(PAGE_MASK << ((index % 64) & !(PAGE - 1)));
        }
        Some(index as Slot)
    }

    #[inline]
    fn record(&mut self, slot: Slot) -> &mut R {
        let offset = self.directory[(slot >> PAGE_BITS) as usize] as usize;
        &mut self.records[offset | (slot as usize & (PAGE - 1))]
    }

    #[inline]
    fn expanded(&mut self) -> &mut Bits {
        &mut self.expanded
    }

    #[inline]
    fn state(&self, lattice: &L, slot: Slot) -> Result<L::State, SearchError<L::State>> {
        dense_state(lattice, slot)
    }

    #[inline]
    fn parent(&mut self, slot: Slot) -> &mut Slot {
        dense_parent(&mut self.parents, self.count, slot)
    }
}
