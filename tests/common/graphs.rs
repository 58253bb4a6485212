//! A directed multigraph that lists predecessors, its metric, and the all-pairs distances of an
//! edge list: the test bed of the searches checked against brute force (`bidirectional`,
//! `incremental`, `variants`).

use covplan::search::{Lattice, Metric, Predecessors};

/// A directed multigraph kept as out- and in-lists; an edge is its number in the list it was
/// built from.
pub(crate) struct Adjacency {
    out: Vec<Vec<(usize, u32)>>,
    into: Vec<Vec<(usize, u32)>>,
}

impl Adjacency {
    /// The graph of `n` states and the edges `(from, to)`, numbered in order.
    pub(crate) fn new(n: usize, edges: impl IntoIterator<Item = (usize, usize)>) -> Self {
        let mut graph = Self {
            out: vec![Vec::new(); n],
            into: vec![Vec::new(); n],
        };
        for (number, (u, v)) in edges.into_iter().enumerate() {
            graph.out[u].push((v, number as u32));
            graph.into[v].push((u, number as u32));
        }
        graph
    }
}

impl Lattice for Adjacency {
    type State = usize;
    type Edge = u32;
    fn successors(&self, state: &usize, out: &mut Vec<(usize, u32)>) {
        out.extend_from_slice(&self.out[*state]);
    }
    fn index_count(&self) -> Option<usize> {
        Some(self.out.len())
    }
    fn index_of(&self, state: &usize) -> Option<usize> {
        (*state < self.out.len()).then_some(*state)
    }
    fn state_at(&self, index: usize) -> Option<usize> {
        (index < self.out.len()).then_some(index)
    }
}

impl Predecessors for Adjacency {
    fn predecessors(&self, state: &usize, out: &mut Vec<(usize, u32)>) {
        out.extend_from_slice(&self.into[*state]);
    }
}

/// Prices an edge by its number in a weight table.
pub(crate) struct Weights<'a>(pub(crate) &'a [f64]);

impl Metric<usize, u32> for Weights<'_> {
    fn cost(&mut self, _: &usize, _: &usize, edge: u32) -> Option<f64> {
        Some(self.0[edge as usize])
    }
}

/// All-pairs shortest distances of `n` states under the edges `(from, to, cost)`.
pub(crate) fn floyd_warshall(n: usize, edges: &[(usize, usize, f64)]) -> Vec<Vec<f64>> {
    let mut d = vec![vec![f64::INFINITY; n]; n];
    for (i, row) in d.iter_mut().enumerate() {
        row[i] = 0.0;
    }
    for &(u, v, w) in edges {
        d[u][v] = d[u][v].min(w);
    }
    for k in 0..n {
        for i in 0..n {
            for j in 0..n {
                d[i][j] = d[i][j].min(d[i][k] + d[k][j]);
            }
        }
    }
    d
}
