//! A graph whose edges carry an estimate and a true cost, and its logging metric: the lazy
//! searches' test bed (`lazy` and `unitsquare` tests).

use std::cell::RefCell;

use covplan::search::{Lattice, Metric};

/// A directed graph with, per edge, an estimate and a true cost (`None`: blocked).
#[derive(Clone, Debug, Default)]
pub(crate) struct Graph {
    /// `adjacency[u]` = (v, edge id).
    pub(crate) adjacency: Vec<Vec<(u32, usize)>>,
    pub(crate) estimates: Vec<f64>,
    pub(crate) costs: Vec<Option<f64>>,
}

impl Graph {
    pub(crate) fn new(vertices: usize) -> Self {
        Self {
            adjacency: vec![Vec::new(); vertices],
            ..Self::default()
        }
    }

    /// Adds `u ↔ v` as two directed edges with the same estimate and cost.
    pub(crate) fn connect(&mut self, u: u32, v: u32, estimate: f64, cost: Option<f64>) {
        self.add(u, v, estimate, cost);
        self.add(v, u, estimate, cost);
    }

    /// Adds the directed edge `u → v`.
    pub(crate) fn add(&mut self, u: u32, v: u32, estimate: f64, cost: Option<f64>) {
        self.adjacency[u as usize].push((v, self.estimates.len()));
        self.estimates.push(estimate);
        self.costs.push(cost);
    }
}

impl Lattice for Graph {
    type State = u32;
    type Edge = usize;

    fn successors(&self, state: &u32, out: &mut Vec<(u32, usize)>) {
        out.extend_from_slice(&self.adjacency[*state as usize]);
    }
    fn index_count(&self) -> Option<usize> {
        Some(self.adjacency.len())
    }
    fn index_of(&self, state: &u32) -> Option<usize> {
        ((*state as usize) < self.adjacency.len()).then_some(*state as usize)
    }
    fn state_at(&self, index: usize) -> Option<u32> {
        (index < self.adjacency.len()).then_some(index as u32)
    }
}

/// The graph's metric, logging every evaluation in order; searches take it by shared
/// reference, so the log stays readable after them.
pub(crate) struct Costs<'g> {
    pub(crate) graph: &'g Graph,
    pub(crate) log: RefCell<Vec<usize>>,
}

impl<'g> Costs<'g> {
    pub(crate) fn new(graph: &'g Graph) -> Self {
        Self {
            graph,
            log: RefCell::new(Vec::new()),
        }
    }

    pub(crate) fn evaluations(&self) -> Vec<usize> {
        self.log.borrow().clone()
    }
}

impl Metric<u32, usize> for &Costs<'_> {
    fn cost(&mut self, _from: &u32, _to: &u32, edge: usize) -> Option<f64> {
        self.log.borrow_mut().push(edge);
        self.graph.costs[edge]
    }
    fn estimate(&self, _from: &u32, _to: &u32, edge: usize) -> f64 {
        self.graph.estimates[edge]
    }
}
