//! Heuristics for an arm on its task lattice: the certified bound for any arm, the joint
//! distance and the paper's straight line for planar ones.

use std::f64::consts::TAU;

use super::{
    ArmMetric, ArmNodes, CostRule, EdgeCost, MetricError, TaskArm, TaskLattice, Tensor,
    scaled_length, tensor_length,
};
use crate::kinematics::{Covariance, Joints, PlanarArm, Pose, wrap_angle, wrap_joints};
use crate::lattice::Se2Cell;
use crate::search::{Admissibility, Heuristic};

/// The certified bound `h(x) = c·|x_goal − x|_W` (the task increment of the straight motion to
/// the goal: heading difference wrapped, or the rotation angle in space), with the `c` and
/// `W = diag(1, …, 1, r, …, r)` of the metric's [`bound`](ArmMetric::bound). **Consistent**, hence
/// admissible, for every tensor and cost rule (docs/background.md, "The certified bound"):
/// every edge costs at least `c·|Δx|_W`, and the triangle inequality does the rest. Also weak:
/// on the 3-link lattice it saves about 12 % of Dijkstra's expansions. For the Euclidean metric
/// it is the exact straight-line distance.
#[derive(Debug)]
pub struct CertifiedBound<'n, const N: usize, A = PlanarArm<N>, const D: usize = 3>
where
    A: TaskArm<N, D>,
{
    nodes: &'n ArmNodes<N, A, D>,
    goal: A::Pose,
    bound: (f64, f64),
}

impl<const N: usize, A: TaskArm<N, D>, const D: usize> Clone for CertifiedBound<'_, N, A, D> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<const N: usize, A: TaskArm<N, D>, const D: usize> Copy for CertifiedBound<'_, N, A, D> {}

impl<'n, const N: usize, A: TaskArm<N, D>, const D: usize> CertifiedBound<'n, N, A, D> {
    /// The bound to `goal` with `metric`'s constants ([`ArmMetric::bound`]).
    pub fn new(
        metric: &ArmMetric<'n, N, A, D>,
        goal: <A::Lattice as crate::search::Lattice>::State,
    ) -> Self {
        let nodes = metric.nodes();
        Self {
            nodes,
            goal: nodes.lattice().pose(goal),
            bound: metric.bound(),
        }
    }
}

impl<const N: usize, A: TaskArm<N, D>, const D: usize>
    Heuristic<<A::Lattice as crate::search::Lattice>::State> for CertifiedBound<'_, N, A, D>
{
    fn estimate(&mut self, state: &<A::Lattice as crate::search::Lattice>::State) -> f64 {
        let (c, r) = self.bound;
        let d = A::increment(&self.nodes.lattice().pose(*state), &self.goal);
        c * scaled_length(&d, r)
    }

    fn admissibility(&self) -> Admissibility {
        Admissibility::Consistent
    }
}

/// The joint-space distance to the goal, `h(x) = min_g ‖wrap(q(x) − g)‖_Σ` over the goal's
/// configurations `g`, with `q(x)` the node's configuration.
///
/// - **3 links**: the goal's own configuration. The task space of one elbow branch is isometric
///   to flat joint space, so this is the exact geodesic distance (docs/background.md, "Three links: a flat task space").
/// - **4 links**: the goal's self-motion curve (every configuration with the goal's pose), sampled
///   at 720 angles of link 3 on both elbows, less the largest gap between samples so that the
///   sampling cannot overestimate.
///
/// What it promises depends on the edge costs ([`admissibility`](Heuristic::admissibility)):
/// with [`CostRule::JointChord`] and a diagonal Σ every path costs at least the joint distance
/// (triangle inequality), so it is consistent for 3 links and admissible for 4. With the
/// quadrature rules a path's cost only approximates its joint-space length (a 90° heading edge
/// under trapezoid can undercut it; the reference study measured `h > h*` on 6 % of nodes, by up to 1.45×),
/// and a non-diagonal Σ makes the componentwise wrap inexact; it is then labelled
/// [inadmissible](Admissibility::Inadmissible).
///
/// A node that is not usable gets `+∞`: no path runs through it.
#[derive(Clone, Debug)]
pub struct JointDistance<'n, const N: usize> {
    nodes: &'n ArmNodes<N>,
    targets: Vec<Joints<N>>,
    margin: f64,
    admissibility: Admissibility,
}

/// Samples of the 4-link self-motion curve.
const SELF_MOTION_SAMPLES: usize = 720;

impl<'n, const N: usize> JointDistance<'n, N> {
    /// The joint distance to `goal` for `metric`'s arm.
    ///
    /// # Errors
    ///
    /// [`MetricError::UnsupportedLinks`] for arms other than 3 or 4 links, and
    /// [`MetricError::UnusableGoal`] when the goal is not a usable node.
    pub fn new(metric: &ArmMetric<'n, N>, goal: Se2Cell) -> Result<Self, MetricError> {
        let nodes = metric.nodes();
        let pose = nodes.lattice().pose(goal);
        let unusable = |reason| MetricError::UnusableGoal { pose, reason };
        let (targets, margin) = match N {
            3 => (vec![nodes.node(goal).map_err(unusable)?.q], 0.0),
            4 => {
                nodes.node(goal).map_err(unusable)?;
                self_motion(nodes.arm(), nodes.sigma(), &pose)
            }
            links => return Err(MetricError::UnsupportedLinks { links }),
        };
        let exact = matches!(
            metric.edge_cost(),
            EdgeCost::Covariant {
                rule: CostRule::JointChord,
                ..
            }
        ) && nodes.sigma().is_diagonal();
        let admissibility = match (exact, N) {
            (true, 3) => Admissibility::Consistent,
            (true, _) => Admissibility::Admissible,
            (false, _) => Admissibility::Inadmissible,
        };
        Ok(Self {
            nodes,
            targets,
            margin,
            admissibility,
        })
    }

    /// How much the 4-link sampling is allowed for (zero for 3 links).
    pub fn margin(&self) -> f64 {
        self.margin
    }
}

/// The 4-link self-motion curve of `pose` (all `q` with that pose): for each absolute angle `α`
/// of link 3, the wrist `w' = p − L₄u(φ) − L₃u(α)` is solved for links 1 and 2 on both elbows.
///
/// Returns the samples and the margin: the largest Σ-distance between neighbouring samples, the
/// two elbows' samples at each end of a feasible range of `α` counting as neighbours (the
/// elbows meet there). A point of the curve lies within half an arc of a sample; taking a whole
/// chord allows for arcs up to twice their chords (near the folds), so the sampled minimum less
/// the margin does not overestimate.
pub(super) fn self_motion<const N: usize>(
    arm: &PlanarArm<N>,
    sigma: &Covariance<N>,
    pose: &Pose,
) -> (Vec<Joints<N>>, f64) {
    let links = arm.links();
    let (l1, l2, l3, l4) = (links[0], links[1], links[2], links[3]);
    let (sin, cos) = pose.phi.sin_cos();
    let (px, py) = (pose.x - l4 * cos, pose.y - l4 * sin);
    let mut targets = Vec::with_capacity(2 * SELF_MOTION_SAMPLES);
    let mut gap: f64 = 0.0;
    let mut previous: Option<[Joints<N>; 2]> = None;
    let mut distance = |a: &Joints<N>, b: &Joints<N>| {
        gap = gap.max(sigma.norm(&wrap_joints(&(a - b))));
    };
    for step in 0..=SELF_MOTION_SAMPLES {
        let alpha = step as f64 * TAU / SELF_MOTION_SAMPLES as f64;
        let (sin_a, cos_a) = alpha.sin_cos();
        let (wx, wy) = (px - l3 * cos_a, py - l3 * sin_a);
        let cos_elbow = (wx * wx + wy * wy - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
        if !(-1.0..=1.0).contains(&cos_elbow) {
            if let Some([up, down]) = previous.take() {
                distance(&up, &down);
            }
            continue;
        }
        let both = [1.0, -1.0].map(|sign: f64| {
            let q2 = sign * cos_elbow.acos();
            let q1 = wy.atan2(wx) - (l2 * q2.sin()).atan2(l1 + l2 * cos_elbow);
            let mut q = Joints::<N>::zeros();
            q[0] = wrap_angle(q1);
            q[1] = q2;
            q[2] = wrap_angle(alpha - q1 - q2);
            q[3] = wrap_angle(pose.phi - alpha);
            q
        });
        match previous {
            Some(before) => (0..2).for_each(|b| distance(&both[b], &before[b])),
            None if step > 0 => distance(&both[0], &both[1]),
            None => {}
        }
        previous = Some(both);
        if step < SELF_MOTION_SAMPLES {
            targets.extend(both);
        }
    }
    (targets, gap)
}

impl<const N: usize> Heuristic<Se2Cell> for JointDistance<'_, N> {
    fn estimate(&mut self, state: &Se2Cell) -> f64 {
        let Ok(node) = self.nodes.node(*state) else {
            return f64::INFINITY;
        };
        let sigma = self.nodes.sigma();
        let nearest = self
            .targets
            .iter()
            .map(|g| sigma.norm_squared(&wrap_joints(&(node.q - g))))
            .fold(f64::INFINITY, f64::min);
        (nearest.max(0.0).sqrt() - self.margin).max(0.0)
    }

    fn admissibility(&self) -> Admissibility {
        self.admissibility
    }
}

/// The paper's heuristic: the straight task-space segment to the goal priced with the tensor at
/// the node, `h(x) = sqrt(dᵀ T(x) d)`, `d = x_goal − x` (heading wrapped).
///
/// **Not admissible** and not consistent: on the 3-link lattice it exceeds the true cost to go
/// on about half the nodes, by up to 11×, and A\* with it returned paths 5–8 % costlier on
/// average, 64 % at worst, while expanding 5–8× fewer nodes (docs/background.md, "The paper's straight-line heuristic"). Use it to replicate
/// the paper, or as a deliberately greedy heuristic, and report it as such.
#[derive(Clone, Copy, Debug)]
pub struct StraightLine<'n, const N: usize> {
    nodes: &'n ArmNodes<N>,
    goal: Pose,
    tensor: Tensor,
}

impl<'n, const N: usize> StraightLine<'n, N> {
    /// The paper's heuristic to `goal`, with `metric`'s tensor (`M` for a Euclidean metric).
    pub fn new(metric: &ArmMetric<'n, N>, goal: Se2Cell) -> Self {
        let nodes = metric.nodes();
        let tensor = match metric.edge_cost() {
            EdgeCost::Covariant { tensor, .. } => tensor,
            EdgeCost::Euclidean { .. } => Tensor::InversePullback,
        };
        Self {
            nodes,
            goal: nodes.lattice().pose(goal),
            tensor,
        }
    }
}

impl<const N: usize> Heuristic<Se2Cell> for StraightLine<'_, N> {
    fn estimate(&mut self, state: &Se2Cell) -> f64 {
        let Ok(node) = self.nodes.node(*state) else {
            return f64::INFINITY;
        };
        let d = self.nodes.lattice().pose(*state).difference(&self.goal);
        tensor_length(node.tensor(self.tensor), &d)
    }

    fn admissibility(&self) -> Admissibility {
        Admissibility::Inadmissible
    }
}
