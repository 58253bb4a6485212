//! `petgraph` graphs as lattices.

use petgraph::Direction;
use petgraph::visit::{EdgeRef, IntoEdges, IntoEdgesDirected, IntoNodeIdentifiers, NodeIndexable};

use crate::search::{Lattice, Metric, Predecessors, State};

/// A `petgraph` graph as a [`Lattice`]: `Graph`, `StableGraph`, `Csr`, ... (through a shared
/// reference), directed or undirected. (petgraph's `GraphMap` is not enabled here; its
/// `to_index` panics for a node it does not hold.)
///
/// The states are the graph's node identifiers, the dense index is petgraph's `NodeIndexable`
/// index, and each successor's edge is its petgraph edge reference, so parallel edges stay
/// apart. Price edges with [`EdgeWeights`] for numeric weights, or with your own [`Metric`] over
/// the edge reference.
///
/// # Example
///
/// ```
/// use covplan::lattice::{EdgeWeights, GraphLattice};
/// use covplan::petgraph::graph::DiGraph;
/// use covplan::search::{Dijkstra, GoalState};
///
/// let mut graph = DiGraph::<(), f64>::new();
/// let [a, b, c] = [(); 3].map(|()| graph.add_node(()));
/// graph.extend_with_edges([(a, b, 1.0), (b, c, 1.0), (a, c, 5.0)]);
/// let lattice = GraphLattice::new(&graph);
/// let path = Dijkstra::new(&lattice, EdgeWeights).search(&a, GoalState(c))?;
/// assert_eq!(path.states, [a, b, c]);
/// assert_eq!(path.cost, 2.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug)]
pub struct GraphLattice<G> {
    graph: G,
    /// Which indices below `node_bound` hold a node (a `StableGraph` has holes).
    present: Vec<bool>,
}

impl<G> GraphLattice<G>
where
    G: IntoNodeIdentifiers + NodeIndexable,
{
    /// The lattice of `graph`. Takes `O(V)` to record which indices hold nodes.
    pub fn new(graph: G) -> Self {
        let mut present = vec![false; graph.node_bound()];
        for node in graph.node_identifiers() {
            present[graph.to_index(node)] = true;
        }
        Self { graph, present }
    }

    /// The graph.
    pub fn graph(&self) -> G
    where
        G: Copy,
    {
        self.graph
    }
}

impl<G> Lattice for GraphLattice<G>
where
    G: IntoEdges + NodeIndexable,
    G::NodeId: State,
{
    type State = G::NodeId;
    type Edge = G::EdgeRef;

    #[inline]
    fn successors(&self, node: &G::NodeId, out: &mut Vec<(G::NodeId, G::EdgeRef)>) {
        let node = *node;
        out.extend(self.graph.edges(node).map(|edge| {
            let next = if edge.source() == node {
                edge.target()
            } else {
                edge.source()
            };
            (next, edge)
        }));
    }

    fn index_count(&self) -> Option<usize> {
        Some(self.present.len())
    }

    #[inline]
    fn index_of(&self, node: &G::NodeId) -> Option<usize> {
        let index = self.graph.to_index(*node);
        (self.present.get(index) == Some(&true)).then_some(index)
    }

    #[inline]
    fn state_at(&self, index: usize) -> Option<G::NodeId> {
        (self.present.get(index) == Some(&true)).then(|| self.graph.from_index(index))
    }
}

/// The edges into a node: for a directed graph its incoming edges, for an undirected one all its
/// edges.
impl<G> Predecessors for GraphLattice<G>
where
    G: IntoEdgesDirected + NodeIndexable,
    G::NodeId: State,
{
    #[inline]
    fn predecessors(&self, node: &G::NodeId, out: &mut Vec<(G::NodeId, G::EdgeRef)>) {
        let node = *node;
        out.extend(
            self.graph
                .edges_directed(node, Direction::Incoming)
                .map(|edge| {
                    let before = if edge.target() == node {
                        edge.source()
                    } else {
                        edge.target()
                    };
                    (before, edge)
                }),
        );
    }
}

/// The metric of a graph whose edge weights are numbers (`f64`, `f32`, `u32`, `i32`, ...): an
/// edge costs its weight.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EdgeWeights;

impl<S, R> Metric<S, R> for EdgeWeights
where
    R: EdgeRef,
    R::Weight: Copy + Into<f64>,
{
    #[inline]
    fn cost(&mut self, _from: &S, _to: &S, edge: R) -> Option<f64> {
        Some((*edge.weight()).into())
    }
}
