//! Lattices and queue lists shared by the `search_*` tests.

use covplan::search::{FnLattice, QueueKind};

pub(crate) const QUEUES: [QueueKind; 3] = [
    QueueKind::BinaryHeap,
    QueueKind::DecreaseKey,
    QueueKind::Auto,
];

/// The unbounded line `n → n + 1` (cost 1) that never reaches its goal.
pub(crate) fn unbounded_line() -> FnLattice<u64, impl FnMut(&u64) -> [(u64, f64); 1]> {
    FnLattice::new(|&n: &u64| [(n + 1, 1.0)])
}

/// A lattice from an explicit list of `(from, to, cost)` edges over `usize` states.
pub(crate) fn edge_list(
    edges: &[(usize, usize, f64)],
) -> FnLattice<usize, impl FnMut(&usize) -> Vec<(usize, f64)> + use<>> {
    let edges = edges.to_vec();
    FnLattice::new(move |&v: &usize| {
        edges
            .iter()
            .filter(|&&(from, _, _)| from == v)
            .map(|&(_, to, cost)| (to, cost))
            .collect()
    })
}
