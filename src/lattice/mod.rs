//! Implicit graphs to search: N-dimensional grids and `petgraph` graphs.
//!
//! | lattice | state | edge | metric | heuristic |
//! | --- | --- | --- | --- | --- |
//! | [`Grid`] (4/8-connected 2-D, 6/26-connected 3-D, any D) | [`Cell`] | step number | [`GridCost`] | [`GridDistance`] |
//! | [`GraphLattice`] over `&Graph`, `&StableGraph`, ... | `NodeIndex` | edge reference | [`EdgeWeights`] | your own |

mod graph;
mod grid;

pub use graph::{EdgeWeights, GraphLattice};
pub use grid::{Cell, Grid, GridCost, GridDistance, GridError, Neighbourhood, Step};
