//! The optional capability of listing the edges into a state, and a check of its contract.

use super::Lattice;

/// A lattice that can also list the edges *into* a state: what searches from the goal backwards
/// (bidirectional search, [`Bidirectional`](super::Bidirectional)) and incremental replanning
/// ([`Lpa`](super::Lpa)) need.
///
/// It is a capability, not a requirement: a lattice without it still runs every one-directional
/// search, and passing it to a search that needs it does not compile.
///
/// # Contract
///
/// `(p, e)` is among the predecessors of `s` exactly when `(s, e)` is among the successors of
/// `p`, with the same edge value `e` (so that a metric prices it as the same edge), and as often.
/// [`check_predecessors`] tests this over every state of a small lattice.
pub trait Predecessors: Lattice {
    /// Appends each state with an edge into `state`, with that edge, to `out`.
    ///
    /// The caller owns and clears `out`.
    fn predecessors(&self, state: &Self::State, out: &mut Vec<(Self::State, Self::Edge)>);
}

impl<L: Predecessors + ?Sized> Predecessors for &L {
    fn predecessors(&self, state: &Self::State, out: &mut Vec<(Self::State, Self::Edge)>) {
        (**self).predecessors(state, out);
    }
}

/// An edge on which [`Predecessors`] and [`Lattice::successors`] disagree, found by
/// [`check_predecessors`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PredecessorMismatch<S> {
    /// The edge's first state.
    pub from: S,
    /// The edge's second state.
    pub to: S,
    /// How often `successors(from)` lists `to` with this edge value.
    pub as_successor: usize,
    /// How often `predecessors(to)` lists `from` with this edge value.
    pub as_predecessor: usize,
}

/// Checks the [`Predecessors`] contract on every state of a lattice with a dense index: each
/// state's predecessors are exactly the states that list it as a successor, with the same edge
/// values, as often. Meant for tests of a new lattice; it takes `O(V·d²)` for `V` states of
/// degree `d`.
///
/// # Errors
///
/// The first [`PredecessorMismatch`] found. A lattice without a dense index has nothing to
/// check and passes.
///
/// # Example
///
/// ```
/// use covplan::lattice::{Grid, Neighbourhood};
/// use covplan::search::check_predecessors;
///
/// let grid = Grid::new([5, 4, 3], Neighbourhood::Full)?;
/// assert_eq!(check_predecessors(&grid), Ok(()));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn check_predecessors<L>(lattice: &L) -> Result<(), PredecessorMismatch<L::State>>
where
    L: Predecessors,
    L::Edge: PartialEq,
{
    let (mut forward, mut backward, mut listed) = (Vec::new(), Vec::new(), Vec::new());
    for index in 0..lattice.index_count().unwrap_or(0) {
        let Some(from) = lattice.state_at(index) else {
            continue;
        };
        forward.clear();
        lattice.successors(&from, &mut forward);
        for (to, edge) in &forward {
            let count = |list: &[(L::State, L::Edge)], other: &L::State| {
                list.iter().filter(|(s, e)| s == other && e == edge).count()
            };
            backward.clear();
            lattice.predecessors(to, &mut backward);
            let (as_successor, as_predecessor) = (count(&forward, to), count(&backward, &from));
            if as_successor != as_predecessor {
                return Err(PredecessorMismatch {
                    from,
                    to: to.clone(),
                    as_successor,
                    as_predecessor,
                });
            }
        }
        // Every predecessor listed must be matched by a successor edge: counted the other way.
        backward.clear();
        lattice.predecessors(&from, &mut backward);
        for (before, edge) in &backward {
            listed.clear();
            lattice.successors(before, &mut listed);
            let as_successor = listed
                .iter()
                .filter(|(s, e)| *s == from && e == edge)
                .count();
            let as_predecessor = backward
                .iter()
                .filter(|(s, e)| s == before && e == edge)
                .count();
            if as_successor != as_predecessor {
                return Err(PredecessorMismatch {
                    from: before.clone(),
                    to: from,
                    as_successor,
                    as_predecessor,
                });
            }
        }
    }
    Ok(())
}
