//! The lattice metric of an arm: covariant or Euclidean edge costs over cached nodes.

use super::{
    ArmNodes, CostRule, MetricError, Node, Tensor, certified_bound_constant, tensor_length,
    weighted_length,
};
use crate::kinematics::{Pose, wrap_joints};
use crate::lattice::Se2Cell;
use crate::search::{Metric, MetricStats};

/// What an edge of the arm lattice costs.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum EdgeCost {
    /// The covariant length: `tensor` integrated along the edge by `rule`.
    Covariant {
        /// `M` (the paper) or `M*`.
        tensor: Tensor,
        /// How the edge is integrated.
        rule: CostRule,
    },
    /// The task-space length `sqrt(Δx² + Δy² + (r Δφ)²)` (the paper's Euclidean A\*), with the
    /// heading scale `r` in metres per radian.
    Euclidean {
        /// `r`; the baseline's costs depend on it, so reports should state it.
        heading_scale: f64,
    },
}

impl Default for EdgeCost {
    /// The covariant length under `M` with the trapezoid rule.
    fn default() -> Self {
        Self::Covariant {
            tensor: Tensor::default(),
            rule: CostRule::default(),
        }
    }
}

/// An edge is rejected as a jump between IK branches when its joint chord is this many times
/// longer (in the Σ-norm) than the least joint motion that makes its task increment.
const BRANCH_JUMP_FACTOR: f64 = 3.0;

/// The heading scale of the certified bound `c·|Δx|_W` of covariant costs (any positive value
/// gives a valid bound).
const BOUND_HEADING_SCALE: f64 = 1.0;

/// The [`Metric`] of an arm on the SE(2) lattice: an edge costs what [`EdgeCost`] says, and is
/// not traversable when either end node (or, for rules with interior points, a point inside it)
/// is unusable, or, under the canonical policy, when it jumps between IK branches.
///
/// Node data comes from a shared [`ArmNodes`] table, so a node is solved once however many
/// edges and heuristics ask for it. With cached end nodes an edge costs a few tensor products
/// (tens of nanoseconds); [`CostRule::Midpoint`] and [`CostRule::GaussLegendre2`] add inverse
/// kinematics inside the edge, and are worth an [`EdgeCache`](crate::search::EdgeCache).
///
/// The [`estimate`](Metric::estimate) of every edge is the certified bound `c·|Δx|_W` (the exact
/// cost for [`EdgeCost::Euclidean`]), never above the true cost.
///
/// # Branch jumps (canonical policy)
///
/// An edge is rejected when `‖wrap(q_b − q_a)‖_Σ > 3 · max(sqrt(dᵀM*_a d), sqrt(dᵀM*_b d))`:
/// the end configurations are much farther apart than the task motion `d` needs, so the
/// configurations belong to different IK branches and the chord would swing the arm through
/// a motion the cost does not see. The test is symmetric, so the lattice stays undirected.
///
/// # Example
///
/// ```
/// use covplan::kinematics::{Covariance, IkSettings, Joints, PlanarArm, Pose};
/// use covplan::lattice::Se2Lattice;
/// use covplan::metric::{ArmMetric, ArmNodes, CertifiedBound, EdgeCost, IkPolicy};
/// use covplan::search::{AStar, GoalState};
///
/// let arm = PlanarArm::new([1.0, 0.8, 0.6])?;
/// let sigma = Covariance::from_std_devs([1.0, 0.5, 0.25])?;
/// let lattice = Se2Lattice::around_base(arm.reach(), 0.2, 4)?;
/// let policy = IkPolicy::Canonical { reference: Joints::from([0.5, 1.0, 0.0]) };
/// let nodes = ArmNodes::new(arm, sigma, lattice, policy, IkSettings::default())?;
/// let up = std::f64::consts::FRAC_PI_2;
/// let start = nodes.lattice().cell_at(&Pose::new(1.2, 1.0, up))?;
/// let goal = nodes.lattice().cell_at(&Pose::new(-1.2, 1.0, up))?;
///
/// let metric = ArmMetric::new(&nodes, EdgeCost::default())?;
/// let heuristic = CertifiedBound::new(&metric, goal);
/// let path = AStar::new(nodes.lattice(), metric, heuristic).search(&start, GoalState(goal))?;
/// assert!(path.cost > 2.5 && path.cost < 3.0);
/// assert!(path.stats.metric.node_computations > 0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Copy, Debug)]
pub struct ArmMetric<'n, const N: usize> {
    nodes: &'n ArmNodes<N>,
    cost: EdgeCost,
    /// `c` and `r` of the estimate `c·|Δx|_W`.
    bound: (f64, f64),
    edge_computations: u64,
}

impl<'n, const N: usize> ArmMetric<'n, N> {
    /// The metric `cost` over the nodes of `nodes`.
    ///
    /// # Errors
    ///
    /// [`MetricError::InvalidHeadingScale`] for a Euclidean heading scale that is not finite and
    /// positive.
    pub fn new(nodes: &'n ArmNodes<N>, cost: EdgeCost) -> Result<Self, MetricError> {
        let bound = match cost {
            EdgeCost::Euclidean { heading_scale } => {
                if !(heading_scale.is_finite() && heading_scale > 0.0) {
                    return Err(MetricError::InvalidHeadingScale {
                        value: heading_scale,
                    });
                }
                (1.0, heading_scale)
            }
            EdgeCost::Covariant { .. } => (
                certified_bound_constant(nodes.arm(), nodes.sigma(), BOUND_HEADING_SCALE),
                BOUND_HEADING_SCALE,
            ),
        };
        Ok(Self {
            nodes,
            cost,
            bound,
            edge_computations: 0,
        })
    }

    /// The node table.
    pub fn nodes(&self) -> &'n ArmNodes<N> {
        self.nodes
    }

    /// What edges cost.
    pub fn edge_cost(&self) -> EdgeCost {
        self.cost
    }

    /// `(c, r)` of the certified lower bound `cost ≥ c·|Δx|_W`, `W = diag(1, 1, r)`.
    pub fn bound(&self) -> (f64, f64) {
        self.bound
    }

    /// The cost of the edge `a → b` with task increment `d`, from `a`'s pose `from`, once both
    /// ends are known to be usable.
    fn between(&self, from: &Pose, a: &Node<N>, b: &Node<N>, d: &[f64; 3]) -> Option<f64> {
        let (tensor, rule) = match self.cost {
            EdgeCost::Euclidean { heading_scale } => {
                return Some(weighted_length(d, heading_scale));
            }
            EdgeCost::Covariant { tensor, rule } => (tensor, rule),
        };
        let at = |t: f64| -> Option<f64> {
            let pose = Pose::new(from.x + t * d[0], from.y + t * d[1], from.phi + t * d[2]);
            let node = self.nodes.interior(&pose, a).ok()?;
            Some(tensor_length(node.tensor(tensor), d))
        };
        Some(match rule {
            CostRule::LeftPoint => tensor_length(a.tensor(tensor), d),
            CostRule::Trapezoid => {
                0.5 * (tensor_length(a.tensor(tensor), d) + tensor_length(b.tensor(tensor), d))
            }
            CostRule::Midpoint => at(0.5)?,
            CostRule::GaussLegendre2 => {
                let offset = 0.5 / 3.0_f64.sqrt();
                0.5 * (at(0.5 - offset)? + at(0.5 + offset)?)
            }
            CostRule::JointChord => self.nodes.sigma().norm(&wrap_joints(&(b.q - a.q))),
        })
    }

    /// Whether the configurations of `a` and `b` are too far apart for the task motion `d`.
    fn jumps(&self, a: &Node<N>, b: &Node<N>, d: &[f64; 3]) -> bool {
        let least = tensor_length(&a.m_star, d).max(tensor_length(&b.m_star, d));
        let chord = self.nodes.sigma().norm(&wrap_joints(&(b.q - a.q)));
        chord > BRANCH_JUMP_FACTOR * least
    }
}

impl<const N: usize> Metric<Se2Cell, u8> for ArmMetric<'_, N> {
    fn cost(&mut self, from: &Se2Cell, to: &Se2Cell, edge: u8) -> Option<f64> {
        self.edge_computations += 1;
        let lattice = self.nodes.lattice();
        let d = lattice.moves().get(usize::from(edge))?.increment;
        let pose = lattice.pose(*from);
        if self.nodes.is_seeded() {
            let a = self.nodes.settled(*from).ok()?;
            let b = self.nodes.seeded_from(*to, &a).ok()?;
            return self.between(&pose, &a, &b, &d);
        }
        let a = self.nodes.canonical(*from).as_ref().ok()?;
        let b = self.nodes.canonical(*to).as_ref().ok()?;
        if self.jumps(a, b, &d) {
            return None;
        }
        self.between(&pose, a, b, &d)
    }

    fn estimate(&self, _from: &Se2Cell, _to: &Se2Cell, edge: u8) -> f64 {
        let (c, r) = self.bound;
        self.nodes
            .lattice()
            .moves()
            .get(usize::from(edge))
            .map_or(0.0, |step| c * weighted_length(&step.increment, r))
    }

    fn route_dependent(&self) -> bool {
        self.nodes.is_seeded()
    }

    fn settle(&mut self, state: &Se2Cell, parent: Option<&Se2Cell>) {
        if self.nodes.is_seeded() {
            // Recorded in the table; an unusable node fails the costs of its edges.
            let _ = self.nodes.settle(*state, parent.copied());
        }
    }

    fn stats(&self) -> MetricStats {
        MetricStats {
            edge_computations: self.edge_computations,
            ..self.nodes.stats()
        }
    }
}
