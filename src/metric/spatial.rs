//! The spatial arm on the SE(3) lattice as a [`TaskArm`]: the node table, metric and bound of
//! the plane, at `D = 6`.

use nalgebra::{Isometry3, SMatrix, SVector};

use super::tensor::tensors_with_gram;
use super::{ArmMetric, ArmNodes, CertifiedBound, Node, QueryError, TaskArm, TaskLattice, Tensors};
use crate::collision::SpatialWorkspace;
use crate::kinematics::spatial::{SpatialArm, smallest_singular_value};
use crate::kinematics::{Covariance, IkSettings, Joints, Unusable};
use crate::lattice::{Se3Cell, Se3Error, Se3Lattice};

/// What a usable node of a spatial arm knows: [`Node`] with 6 × 6 tensors.
pub type SpatialNode<const N: usize> = Node<N, 6>;

/// The node table of a spatial arm on an SE(3) lattice: [`ArmNodes`] at `D = 6`.
///
/// # Example
///
/// ```
/// use covplan::kinematics::spatial::models;
/// use covplan::kinematics::{Covariance, IkSettings, Joints};
/// use covplan::lattice::{Orientations, Se3Lattice};
/// use covplan::metric::{IkPolicy, SpatialNodes, TaskLattice};
///
/// let lattice = Se3Lattice::new([0.3, -0.3, 0.2], [0.6, 0.3, 0.6], 0.05, Orientations::yaw_only(8)?)?;
/// let sigma = Covariance::from_std_devs([0.01; 7])?;
/// let policy = IkPolicy::Canonical { reference: Joints::from(models::PANDA_READY) };
/// let nodes = SpatialNodes::new(models::panda(), sigma, lattice, policy, IkSettings::default())?;
/// let cell = nodes.lattice().cell([2, 6, 4, 0]).ok_or("no cell")?;
/// let node = nodes.node(cell)?;
/// let reached = models::panda().pose(&node.q);
/// assert!((reached.translation.vector - nodes.lattice().pose(cell).translation.vector).norm() < 1e-9);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub type SpatialNodes<const N: usize> = ArmNodes<N, SpatialArm<N>, 6>;

/// The metric of a spatial arm on the SE(3) lattice: [`ArmMetric`] at `D = 6`, edges integrated
/// along the motion of [`twist_between`](crate::kinematics::spatial::twist_between) their two
/// cells' poses, with [`EdgeCost::Euclidean`](super::EdgeCost::Euclidean)'s `heading_scale`
/// the rotation scale (metres per radian).
pub type SpatialMetric<'n, const N: usize> = ArmMetric<'n, N, SpatialArm<N>, 6>;

/// The heuristic `c·‖x − x_goal‖_W` of a [`SpatialMetric`]: [`CertifiedBound`] at `D = 6`, the
/// distance in the product metric of positions and rotation angles,
/// `sqrt(|p − p_g|² + r²θ(R, R_g)²)`.
pub type SpatialBound<'n, const N: usize> = CertifiedBound<'n, N, SpatialArm<N>, 6>;

/// Why a spatial query's start or goal cannot be planned from or to.
pub type SpatialQueryError = QueryError<Isometry3<f64>, Se3Error>;

impl std::fmt::Display for SpatialQueryError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.write(f, |pose| {
            let p = pose.translation.vector;
            let (roll, pitch, yaw) = pose.rotation.euler_angles();
            format!(
                "(position {:.4} {:.4} {:.4} m, rpy {:.2} {:.2} {:.2}°)",
                p.x,
                p.y,
                p.z,
                roll.to_degrees(),
                pitch.to_degrees(),
                yaw.to_degrees()
            )
        })
    }
}

impl TaskLattice<6> for Se3Lattice {
    type Pose = Isometry3<f64>;
    type Error = Se3Error;

    fn cell_count(&self) -> usize {
        self.len()
    }

    fn number(cell: Se3Cell) -> u32 {
        cell.0
    }

    fn pose(&self, cell: Se3Cell) -> Isometry3<f64> {
        Se3Lattice::pose(self, cell)
    }

    fn cell_at(&self, pose: &Isometry3<f64>) -> Result<Se3Cell, Se3Error> {
        Se3Lattice::cell_at(self, pose)
    }

    fn increment(&self, from: Se3Cell, edge: u32) -> Option<SVector<f64, 6>> {
        Se3Lattice::increment(self, from, edge)
    }

    fn edge_between(&self, from: Se3Cell, to: Se3Cell) -> Option<u32> {
        Se3Lattice::edge_between(self, from, to)
    }
}

impl<const N: usize> TaskArm<N, 6> for SpatialArm<N> {
    type Lattice = Se3Lattice;
    type Workspace = SpatialWorkspace;

    fn node_tensors(
        &self,
        q: &Joints<N>,
        jacobian: &SMatrix<f64, 6, N>,
        sigma: &Covariance<N>,
        settings: &IkSettings,
    ) -> Result<Tensors<6>, Unusable> {
        let gram = jacobian * jacobian.transpose();
        self.validate_gram(q, &gram, settings)?;
        tensors_with_gram(jacobian, &gram, sigma).ok_or_else(|| Unusable::IllConditioned {
            sigma_min: smallest_singular_value(jacobian),
            threshold: settings.min_singular_value,
        })
    }
}
