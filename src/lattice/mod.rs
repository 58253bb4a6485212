//! Implicit graphs to search: N-dimensional grids, the SE(2) lattice of the paper and `petgraph`
//! graphs.
//!
//! | lattice | state | edge | metric | heuristic |
//! | --- | --- | --- | --- | --- |
//! | [`Grid`] (4/8-connected 2-D, 6/26-connected 3-D, any D) | [`Cell`] | step number | [`GridCost`] | [`GridDistance`] |
//! | [`Se2Lattice`] (the paper's: positions × headings, 26 successors) | [`Se2Cell`] | move number | `metric::ArmMetric` | `metric::*` |
//! | [`GraphLattice`] over `&Graph`, `&StableGraph`, ... | `NodeIndex` | edge reference | [`EdgeWeights`] | your own |

mod graph;
mod grid;
mod se2;

pub use graph::{EdgeWeights, GraphLattice};
pub use grid::{Cell, Grid, GridCost, GridDistance, GridError, Neighbourhood, Step};
pub use se2::{Pose, Se2Cell, Se2Error, Se2Lattice, Se2Move, wrap_angle};
