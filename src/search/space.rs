//! [`SearchSpace`]: per-state storage kept between searches, for many queries on one lattice.

use std::any::Any;
use std::fmt;

use super::queue::Reusable;
use super::store::StampedStore;
use super::{Lattice, SearchError};

/// Storage that searches on one lattice share, so that a query costs what it touches rather
/// than the lattice's size.
///
/// A search started with `search_in` ([`Dijkstra::search_in`](super::Dijkstra::search_in),
/// [`AStar::search_in`](super::AStar::search_in), [`LraStar::search_in`](super::LraStar::search_in))
/// on a lattice with a dense index keeps its per-state records here. Each record carries the
/// number of the search that last wrote it, so a new search starts in `O(1)` and resets a record
/// when it first reaches its state; a search that stopped at a limit leaves nothing behind.
/// Results are those of [`search`](super::AStar::search), bit for bit.
///
/// # Memory
///
/// For each kind of search used with it (Dijkstra's records are 8 bytes, A\*'s 24, LRA\*'s
/// 64), one record and a 4-byte search number per state of the lattice, and one bit: about
/// 12 bytes a state for Dijkstra and 28 for A\*, held until the space is dropped. A lattice
/// without a dense index gains nothing: its searches allocate as [`search`](super::AStar::search)
/// does.
///
/// # Example
///
/// ```
/// use covplan::lattice::{Grid, GridDistance, Neighbourhood};
/// use covplan::search::{AStar, GoalState, SearchSpace};
///
/// fn main() -> Result<(), Box<dyn std::error::Error>> {
///     let grid = Grid::new([1024, 1024], Neighbourhood::Full)?;
///     let mut space = SearchSpace::new();
///     for (from, to) in [([3, 4], [9, 8]), ([500, 500], [505, 510])] {
///         let (start, goal) = (grid.cell(from).ok_or("cell")?, grid.cell(to).ok_or("cell")?);
///         let path = AStar::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
///             .search_in(&mut space, &start, GoalState(goal))?;
///         assert!(path.stats.expansions < 20);
///     }
///     Ok(())
/// }
/// ```
#[derive(Default)]
pub struct SearchSpace {
    /// One store per record type, created on first use.
    stores: Vec<Box<dyn Any>>,
    /// One queue per queue type (and key type), created on first use.
    queues: Vec<Box<dyn Any>>,
}

impl SearchSpace {
    /// An empty space; it allocates when a search first uses it.
    pub fn new() -> Self {
        Self::default()
    }

    /// The store of records `R` for `lattice`, made (or remade, for a lattice of another size)
    /// and started for a new search, and an empty queue `Q` (made by `make` the first time).
    pub(crate) fn parts<L: Lattice, R: Copy + 'static, Q: Reusable + 'static>(
        &mut self,
        lattice: &L,
        unseen: R,
        make: impl FnOnce() -> Q,
    ) -> Result<(&mut StampedStore<R>, &mut Q), SearchError<L::State>> {
        let queue = if let Some(index) = self.queues.iter().position(|q| q.is::<Q>()) {
            index
        } else {
            self.queues.push(Box::new(make()));
            self.queues.len() - 1
        };
        let queue = self.queues[queue]
            .downcast_mut::<Q>()
            .expect("the queue at `index` is a Q");
        queue.clear();
        Ok((Self::store(&mut self.stores, lattice, unseen)?, queue))
    }

    /// The store of records `R` for `lattice`, started for a new search.
    pub(crate) fn dense_store<L: Lattice, R: Copy + 'static>(
        &mut self,
        lattice: &L,
        unseen: R,
    ) -> Result<&mut StampedStore<R>, SearchError<L::State>> {
        Self::store(&mut self.stores, lattice, unseen)
    }

    fn store<'s, L: Lattice, R: Copy + 'static>(
        stores: &'s mut Vec<Box<dyn Any>>,
        lattice: &L,
        unseen: R,
    ) -> Result<&'s mut StampedStore<R>, SearchError<L::State>> {
        let position = stores
            .iter()
            .position(|store| store.downcast_ref::<StampedStore<R>>().is_some());
        let index = match position {
            Some(index)
                if stores[index]
                    .downcast_ref::<StampedStore<R>>()
                    .is_some_and(|store| store.fits(lattice)) =>
            {
                index
            }
            Some(index) => {
                stores[index] = Box::new(StampedStore::new(lattice, unseen)?);
                index
            }
            None => {
                stores.push(Box::new(StampedStore::new(lattice, unseen)?));
                stores.len() - 1
            }
        };
        let store = stores[index]
            .downcast_mut::<StampedStore<R>>()
            .expect("the store at `index` holds records R");
        store.begin();
        Ok(store)
    }
}

impl fmt::Debug for SearchSpace {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("SearchSpace")
            .field("stores", &self.stores.len())
            .field("queues", &self.queues.len())
            .finish()
    }
}
