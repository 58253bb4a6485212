//! [`SearchSpace`]: per-state storage kept between searches, for many queries on one lattice.

use std::any::Any;
use std::fmt;

use super::queue::Reusable;
use super::store::PagedStore;
use super::{Lattice, SearchError};

/// Storage that searches on one lattice share, so that a query costs what it touches rather
/// than the lattice's size.
///
/// A search started with `search_in` ([`Dijkstra::search_in`](super::Dijkstra::search_in),
/// [`AStar::search_in`](super::AStar::search_in), [`LraStar::search_in`](super::LraStar::search_in))
/// on a lattice with a dense index keeps its per-state records here, in pages of 8 consecutive
/// indices handed out as the search first reaches one of their states. A new search gives back
/// the pages of the last one, in time proportional to their number, so a query costs what it
/// touches; the pages in use sit together in memory, which keeps a short query in the cache.
/// A search that stopped at a limit leaves nothing behind. Results are those of
/// [`search`](super::AStar::search), bit for bit.
///
/// # Memory
///
/// For each kind of search used with it, a directory of 4 bytes per 8 states and one bit per
/// state of the lattice (allocated zeroed, so the system supplies memory only for the parts
/// touched), 4 bytes per state for Dijkstra's parents (likewise), and the pages of the largest
/// search so far: 8 records of 8 bytes (Dijkstra), 24 (A\*) or 64 (LRA\*) per page. The queue
/// of each kind keeps its allocation. All of it is held until the space is dropped. A lattice
/// without a dense index gains nothing: its searches allocate as
/// [`search`](super::AStar::search) does.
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
    ) -> Result<(&mut PagedStore<R>, &mut Q), SearchError<L::State>> {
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

    fn store<'s, L: Lattice, R: Copy + 'static>(
        stores: &'s mut Vec<Box<dyn Any>>,
        lattice: &L,
        unseen: R,
    ) -> Result<&'s mut PagedStore<R>, SearchError<L::State>> {
        let position = stores
            .iter()
            .position(|store| store.downcast_ref::<PagedStore<R>>().is_some());
        let index = match position {
            Some(index)
                if stores[index]
                    .downcast_ref::<PagedStore<R>>()
                    .is_some_and(|store| store.fits(lattice)) =>
            {
                index
            }
            Some(index) => {
                stores[index] = Box::new(PagedStore::new(lattice, unseen)?);
                index
            }
            None => {
                stores.push(Box::new(PagedStore::new(lattice, unseen)?));
                stores.len() - 1
            }
        };
        let store = stores[index]
            .downcast_mut::<PagedStore<R>>()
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
