//! Per-state records of a search: a dense `Vec` for indexed lattices, a hash map otherwise.

use rustc_hash::FxHashMap;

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
}

/// Records in discovery order, found through a hash map from states to slots.
pub(crate) struct HashStore<S, R> {
    slots: FxHashMap<S, Slot>,
    states: Vec<S>,
    records: Vec<R>,
    expanded: Bits,
    unseen: R,
}

impl<S, R: Copy> HashStore<S, R> {
    /// An empty store; `unseen` is the record of an unreached state.
    pub(crate) fn new(unseen: R) -> Self {
        Self {
            slots: FxHashMap::default(),
            states: Vec::new(),
            records: Vec::new(),
            expanded: Bits::with_len(0),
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
}

/// Records in a `Vec` indexed by the dense index, kept between searches: each record carries
/// the number of the search that last wrote it, so that a new search starts in `O(1)` and
/// resets a record the first time it reaches its state.
pub(crate) struct StampedStore<R> {
    records: Vec<R>,
    stamps: Vec<u32>,
    search: u32,
    expanded: Bits,
    unseen: R,
}

impl<R: Copy> StampedStore<R> {
    /// A store for searches on `lattice`.
    pub(crate) fn new<L: Lattice>(lattice: &L, unseen: R) -> Result<Self, SearchError<L::State>> {
        let count = dense_count(lattice)?;
        Ok(Self {
            records: vec![unseen; count],
            stamps: vec![0; count],
            search: 0,
            expanded: Bits::with_len(count),
            unseen,
        })
    }

    /// Whether the store fits `lattice` (it was made for one of as many states).
    pub(crate) fn fits<L: Lattice>(&self, lattice: &L) -> bool {
        lattice.index_count() == Some(self.records.len())
    }

    /// Starts a new search: every record reads as unseen from now on. `O(1)`, and `O(states)`
    /// once in 2^32 searches, when the search numbers wrap.
    pub(crate) fn begin(&mut self) {
        self.search = self.search.wrapping_add(1);
        if self.search == 0 {
            self.stamps.fill(0);
            self.search = 1;
        }
    }
}

impl<L: Lattice, R: Copy> Store<L, R> for &mut StampedStore<R> {
    #[inline]
    fn slot(&mut self, lattice: &L, state: &L::State) -> Option<Slot> {
        let index = dense_index(lattice, state, self.records.len())?;
        if self.stamps[index] != self.search {
            self.stamps[index] = self.search;
            self.records[index] = self.unseen;
            self.expanded.set(index as Slot, false);
        }
        Some(index as Slot)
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
}
