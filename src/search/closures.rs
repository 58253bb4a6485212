//! Searches over plain closures, for code written against the `pathfinding` crate.

use std::cell::RefCell;
use std::fmt;
use std::marker::PhantomData;

use super::{
    AStar, Admissibility, Dijkstra, FnHeuristic, Lattice, Metric, Path, SearchError, State,
};

/// A lattice from a closure that lists the successors of a state with their edge costs.
///
/// The edge of each successor is its cost, so pair it with [`CarriedCost`]. It has no dense
/// index; the searches keep their records in a hash map.
///
/// # Example
///
/// ```
/// use covplan::search::{CarriedCost, Dijkstra, FnLattice};
///
/// // A ring of 10 states; stepping forward costs 1, backward 3.
/// let ring = FnLattice::new(|&n: &u32| [((n + 1) % 10, 1.0), ((n + 9) % 10, 3.0)]);
/// let path = Dijkstra::new(&ring, CarriedCost).search(&0, |n: &u32| *n == 8)?;
/// assert_eq!(path.cost, 6.0); // two steps back, not eight forward
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct FnLattice<S, F> {
    successors: RefCell<F>,
    state: PhantomData<fn(&S)>,
}

impl<S, F> FnLattice<S, F> {
    /// The lattice whose successors are `successors(state)`: `(next state, edge cost)` pairs.
    pub fn new(successors: F) -> Self {
        Self {
            successors: RefCell::new(successors),
            state: PhantomData,
        }
    }
}

impl<S, F> fmt::Debug for FnLattice<S, F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("FnLattice").finish_non_exhaustive()
    }
}

impl<S, F, I> Lattice for FnLattice<S, F>
where
    S: State,
    F: FnMut(&S) -> I,
    I: IntoIterator<Item = (S, f64)>,
{
    type State = S;
    type Edge = f64;

    fn successors(&self, state: &S, out: &mut Vec<(S, f64)>) {
        out.extend((self.successors.borrow_mut())(state));
    }
}

/// The metric of lattices whose edges carry their own cost, such as [`FnLattice`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CarriedCost;

impl<S> Metric<S, f64> for CarriedCost {
    fn cost(&mut self, _from: &S, _to: &S, edge: f64) -> Option<f64> {
        Some(edge)
    }
    fn estimate(&self, _from: &S, _to: &S, edge: f64) -> f64 {
        edge
    }
}

/// Dijkstra's algorithm over closures: [`Dijkstra`] on a [`FnLattice`].
///
/// # Arguments
///
/// * `start`: the first state.
/// * `successors`: the `(next state, edge cost)` pairs of a state; costs finite and ≥ 0.
/// * `success`: whether a state is a goal.
///
/// # Returns
///
/// A cheapest path to the nearest goal, with its cost and statistics.
///
/// # Errors
///
/// As [`Dijkstra::search`]: [`SearchError::NoPath`], or [`SearchError::InvalidCost`] for a NaN or
/// negative cost.
///
/// # Complexity
///
/// `O((V + E) log V)` for the `V` states and `E` edges reached.
///
/// # Example
///
/// ```
/// use covplan::search::dijkstra_fn;
///
/// // Reach 37 from 1 by doubling (cost 1) or adding one (cost 1).
/// let path = dijkstra_fn(&1u32, |&n| [(n * 2, 1.0), (n + 1, 1.0)], |&n| n == 37)?;
/// assert_eq!(path.cost, 7.0); // 1 2 4 8 9 18 36 37
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn dijkstra_fn<S, FN, IN, FS>(
    start: &S,
    successors: FN,
    success: FS,
) -> Result<Path<S>, SearchError<S>>
where
    S: State,
    FN: FnMut(&S) -> IN,
    IN: IntoIterator<Item = (S, f64)>,
    FS: FnMut(&S) -> bool,
{
    Dijkstra::new(&FnLattice::new(successors), CarriedCost).search(start, success)
}

/// A\* over closures: [`AStar`] on a [`FnLattice`].
///
/// The heuristic's admissibility is [unknown](super::Admissibility::Unknown) to the search, so
/// it re-opens states when it finds a cheaper route: an admissible heuristic gives an optimal
/// path even if it is not consistent. For a consistent one, [`astar_fn_consistent`] is faster.
///
/// # Arguments
///
/// * `start`: the first state.
/// * `successors`: the `(next state, edge cost)` pairs of a state; costs finite and ≥ 0.
/// * `heuristic`: an estimate of the cost to the goal, ≥ 0; admissible for an optimal path.
/// * `success`: whether a state is a goal.
///
/// # Returns
///
/// The path found, with its cost and statistics.
///
/// # Errors
///
/// As [`AStar::search`].
///
/// # Complexity
///
/// `O((V + E) log V)` for the `V` states and `E` edges reached, with a consistent heuristic.
///
/// # Example
///
/// ```
/// use covplan::search::astar_fn;
///
/// // Knight moves on an unbounded board, from (0, 0) to (7, 5).
/// let moves = [(1, 2), (2, 1), (2, -1), (1, -2), (-1, -2), (-2, -1), (-2, 1), (-1, 2)];
/// let goal = (7i32, 5i32);
/// let path = astar_fn(
///     &(0i32, 0i32),
///     |&(x, y)| moves.map(|(dx, dy)| ((x + dx, y + dy), 1.0)),
///     |&(x, y)| f64::from((goal.0 - x).abs() + (goal.1 - y).abs()) / 3.0,
///     |&p| p == goal,
/// )?;
/// assert_eq!(path.cost, 4.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn astar_fn<S, FN, IN, FH, FS>(
    start: &S,
    successors: FN,
    heuristic: FH,
    success: FS,
) -> Result<Path<S>, SearchError<S>>
where
    S: State,
    FN: FnMut(&S) -> IN,
    IN: IntoIterator<Item = (S, f64)>,
    FH: FnMut(&S) -> f64,
    FS: FnMut(&S) -> bool,
{
    let heuristic = FnHeuristic::new(heuristic);
    AStar::new(&FnLattice::new(successors), CarriedCost, heuristic).search(start, success)
}

/// [`astar_fn`] for a heuristic its caller promises is consistent (`h(u) ≤ cost(u, v) + h(v)`
/// on every edge, as `pathfinding`'s `astar` assumes): the search then never re-opens a state
/// and skips edges into expanded states without looking at them, as `pathfinding` does, so code
/// ported from it runs at least as fast.
///
/// # Arguments
///
/// As [`astar_fn`]; `heuristic` must be consistent, or the path may not be optimal.
///
/// # Returns
///
/// The path found, with its cost and statistics.
///
/// # Errors
///
/// As [`AStar::search`].
///
/// # Complexity
///
/// `O((V + E) log V)` for the `V` states and `E` edges reached; each state is expanded once.
///
/// # Example
///
/// ```
/// use covplan::search::astar_fn_consistent;
///
/// // 4-connected moves on an unbounded board, Manhattan distance to the goal (consistent).
/// let goal = (6i32, -4i32);
/// let path = astar_fn_consistent(
///     &(0i32, 0i32),
///     |&(x, y)| [(x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)].map(|p| (p, 1.0)),
///     |&(x, y)| f64::from((goal.0 - x).abs() + (goal.1 - y).abs()),
///     |&p| p == goal,
/// )?;
/// assert_eq!(path.cost, 10.0);
/// assert_eq!(path.stats.reopened, 0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn astar_fn_consistent<S, FN, IN, FH, FS>(
    start: &S,
    successors: FN,
    heuristic: FH,
    success: FS,
) -> Result<Path<S>, SearchError<S>>
where
    S: State,
    FN: FnMut(&S) -> IN,
    IN: IntoIterator<Item = (S, f64)>,
    FH: FnMut(&S) -> f64,
    FS: FnMut(&S) -> bool,
{
    let heuristic = FnHeuristic::declared(heuristic, Admissibility::Consistent);
    AStar::new(&FnLattice::new(successors), CarriedCost, heuristic).search(start, success)
}
