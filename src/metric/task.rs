//! What the node table and the metric need of an arm and its task lattice, beyond the
//! [`Kinematics`] trait: the planar arm on the SE(2) lattice, and (feature `spatial`) the
//! spatial arm on the SE(3) lattice, implement it.

use std::f64::consts::TAU;
use std::fmt::{Debug, Display};

use nalgebra::SVector;

use super::{Grams, Node, Tensors};
use crate::collision::{ArmWorkspace, Workspace};
use crate::kinematics::{
    Covariance, IkSettings, Joints, Kinematics, PlanarArm, Pose, Unusable, sin_cos, wrap_angle,
};
use crate::lattice::{Se2Cell, Se2Error, Se2Lattice};
use crate::search::Lattice;

/// A lattice of end-effector poses with a dense index: each cell a pose, each edge a straight
/// task motion with a fixed increment.
pub trait TaskLattice<const D: usize>: Lattice<State: Copy, Edge: Debug> + Debug {
    /// The pose of a cell.
    type Pose: Copy + Debug;
    /// Why a pose has no cell.
    type Error: Copy + Debug + Display;

    /// The number of cells (the dense indices are `0..cell_count`).
    fn cell_count(&self) -> usize;

    /// The number a cell carries, in the lattice or not (for messages about cells that are not).
    fn number(cell: Self::State) -> u32;

    /// The pose of `cell`.
    fn pose(&self, cell: Self::State) -> Self::Pose;

    /// The cell whose pose `pose` is, to rounding.
    ///
    /// # Errors
    ///
    /// Why `pose` is not a lattice pose.
    fn cell_at(&self, pose: &Self::Pose) -> Result<Self::State, Self::Error>;

    /// The task increment of `edge` out of `from`; `None` for an edge number the lattice does
    /// not use there (the metric prices the edges the lattice gave it, so the test may be
    /// cheaper than "is the target a cell").
    fn increment(&self, from: Self::State, edge: Self::Edge) -> Option<SVector<f64, D>>;

    /// The edge `from → to`, if `to` is a successor of `from`.
    fn edge_between(&self, from: Self::State, to: Self::State) -> Option<Self::Edge>;
}

/// An arm that plans on a task lattice: its lattice and obstacles, the tensors of a usable
/// node, and the kinematic facts the branch-jump test of [`ArmMetric`](super::ArmMetric) can
/// use to skip work.
pub trait TaskArm<const N: usize, const D: usize>: Kinematics<N, D> + Debug + Sized {
    /// The lattice of its end-effector poses.
    type Lattice: TaskLattice<D, Pose = Self::Pose>;
    /// Its obstacles and collision model.
    type Workspace: ArmWorkspace<Self, N> + Debug;

    /// The fewest joints with which every lattice pose can be a node (a full-rank `D × N`
    /// Jacobian): `D`.
    const FEWEST_JOINTS: usize = D;

    /// The tensors of the node at `q` (Jacobian `jacobian`), after checking that it is usable:
    /// well conditioned and within the joint limits.
    ///
    /// # Errors
    ///
    /// [`Unusable::IllConditioned`] or [`Unusable::OutsideJointLimits`].
    fn node_tensors(
        &self,
        q: &Joints<N>,
        jacobian: &nalgebra::SMatrix<f64, D, N>,
        sigma: &Covariance<N>,
        settings: &IkSettings,
    ) -> Result<Tensors<D>, Unusable>;

    /// Whether `a` and `b` are certainly on different IK branches (a test that is free where
    /// the arm has one, as a 3-link planar arm's elbow sign); `false` when it cannot tell.
    fn crosses_branches(&self, _a: &Joints<N>, _b: &Joints<N>) -> bool {
        false
    }

    /// Whether the end effector at the joint midpoint `a + step / 2` of an edge with task
    /// increment `d` is provably within `limit` of the middle of the edge, without computing
    /// where it is; `false` when it cannot tell.
    fn midpoint_within(
        &self,
        _step: &Joints<N>,
        _d: &SVector<f64, D>,
        _limit: f64,
        _settings: &IkSettings,
    ) -> bool {
        false
    }

    /// The end-effector pose at the joint midpoint `a.q + step / 2` of the edge between the
    /// nodes `a` and `b` (`step` its joint chord); forward kinematics unless the arm knows
    /// better.
    fn midpoint_pose(&self, a: &Node<N, D>, _b: &Node<N, D>, step: &Joints<N>) -> Self::Pose {
        self.pose_at(&(a.q + step * 0.5))
    }
}

impl TaskLattice<3> for Se2Lattice {
    type Pose = Pose;
    type Error = Se2Error;

    fn cell_count(&self) -> usize {
        self.len()
    }

    fn number(cell: Se2Cell) -> u32 {
        cell.0
    }

    fn pose(&self, cell: Se2Cell) -> Pose {
        Se2Lattice::pose(self, cell)
    }

    fn cell_at(&self, pose: &Pose) -> Result<Se2Cell, Se2Error> {
        Se2Lattice::cell_at(self, pose)
    }

    fn increment(&self, _from: Se2Cell, edge: u8) -> Option<SVector<f64, 3>> {
        let step = self.moves().get(usize::from(edge))?;
        Some(SVector::from(step.increment))
    }

    fn edge_between(&self, from: Se2Cell, to: Se2Cell) -> Option<u8> {
        self.move_between(from, to)
    }
}

impl<const N: usize> TaskArm<N, 3> for PlanarArm<N> {
    type Lattice = Se2Lattice;
    type Workspace = Workspace;

    fn node_tensors(
        &self,
        q: &Joints<N>,
        jacobian: &nalgebra::SMatrix<f64, 3, N>,
        sigma: &Covariance<N>,
        settings: &IkSettings,
    ) -> Result<Tensors<3>, Unusable> {
        // The closed forms of the 3 × 3 Gram matrices: a third of the general products' work.
        let grams = Grams::new(jacobian, sigma);
        self.validate(q, &grams.plain, settings)?;
        match grams.inverse_pullback().zip(grams.submersion()) {
            Some((m, m_star)) => Ok(Tensors { m, m_star }),
            None => Err(Unusable::IllConditioned {
                sigma_min: crate::kinematics::smallest_singular_value(jacobian),
                threshold: settings.min_singular_value,
            }),
        }
    }

    fn crosses_branches(&self, a: &Joints<N>, b: &Joints<N>) -> bool {
        // The two branches of a 3-link arm are its elbows.
        N == 3 && a[1].signum() != b[1].signum()
    }

    /// Along the joint motion `a.q + t·step` the position's second derivative is at most
    /// `Σ_k L_k w_k²` (link `k` of length `L_k` turns at `w_k = step_0 + … + step_k`), so the
    /// midpoint lies within an eighth of that of the middle of the end positions (the remainder
    /// of the second difference); the end positions are the edge's ends to the IK tolerance. The
    /// heading is linear in `q`, so its midpoint is exact, and `a`'s heading is the edge start's
    /// to the tolerance. On the 7-link arm this settles most of the edges between the two
    /// factors; it never changes a decision, only skips work.
    fn midpoint_within(
        &self,
        step: &Joints<N>,
        d: &SVector<f64, 3>,
        limit: f64,
        settings: &IkSettings,
    ) -> bool {
        let links = self.links();
        let (mut rate, mut curvature) = (0.0, 0.0);
        for k in 0..N {
            rate += step[k];
            curvature += links[k] * rate * rate;
        }
        // Both ends off their lattice poses by up to the tolerance, and rounding.
        let tolerance = settings.tolerance;
        let margin = 2.0 * tolerance + 1e-11 * self.reach();
        let position = curvature / 8.0 + margin;
        // The middle's heading is the start's plus `d[2] / 2`, the midpoint's `a`'s plus
        // `rate / 2`.
        let heading = wrap_angle(0.5 * (d[2] - rate)).abs() + tolerance + margin;
        position * position + heading * heading <= limit * limit
    }

    /// Mostly without trigonometry: at the joint midpoint each link points along the bisector
    /// of its directions at the two ends, which the nodes' Jacobians hold (column `k` less
    /// column `k + 1` is link `k`'s vector turned by a right angle). A link that turns by
    /// nearly half a turn, where the bisector is ill-conditioned, takes its sine and cosine.
    /// The sines and cosines were a third of a cached edge's time on the 7-link arm.
    fn midpoint_pose(&self, a: &Node<N, 3>, b: &Node<N, 3>, step: &Joints<N>) -> Pose {
        let links = self.links();
        // Link `k`'s vector at `node`, from the Jacobian's lever arms.
        let link = |node: &Node<N, 3>, k: usize| {
            let j = &node.jacobian;
            let (next_x, next_y) = if k + 1 < N {
                (j[(1, k + 1)], -j[(0, k + 1)])
            } else {
                (0.0, 0.0)
            };
            (j[(1, k)] - next_x, -j[(0, k)] - next_y)
        };
        let (mut x, mut y, mut heading, mut turned) = (0.0, 0.0, 0.0, 0.0);
        for k in 0..N {
            // Link `k` turns by the sum of the joint steps up to it, `turned`, on the way.
            turned += step[k];
            heading += a.q[k] + 0.5 * step[k];
            let ((ax, ay), (bx, by)) = (link(a, k), link(b, k));
            let wrapped = wrap_angle(turned);
            if wrapped.abs() < 3.0 {
                // The bisector's angle is the start's plus `wrapped / 2`; the midpoint's is the
                // start's plus `turned / 2`, half a turn away when they differ by an odd
                // number of turns.
                // Rounded by truncation, away from zero: `turns` is within rounding of an integer.
                let turns = ((turned - wrapped) / TAU + 0.5_f64.copysign(turned)) as i64;
                let sign = if turns % 2 == 0 { 1.0 } else { -1.0 };
                let (sum_x, sum_y) = (ax + bx, ay + by);
                let scale = sign * links[k] / (sum_x * sum_x + sum_y * sum_y).sqrt();
                x += scale * sum_x;
                y += scale * sum_y;
            } else {
                let (sin, cos) = sin_cos(heading);
                x += links[k] * cos;
                y += links[k] * sin;
            }
        }
        Pose::new(x, y, wrap_angle(heading))
    }
}

/// The products `[dx², dy², dφ², 2dx·dy, 2dx·dφ, 2dy·dφ]` of a planar increment that its
/// quadratic forms `dᵀTd` take.
#[inline]
pub(crate) fn pair_products(&[dx, dy, dphi]: &[f64; 3]) -> [f64; 6] {
    [
        dx * dx,
        dy * dy,
        dphi * dphi,
        2.0 * dx * dy,
        2.0 * dx * dphi,
        2.0 * dy * dphi,
    ]
}

/// `dᵀ T d` of a symmetric 3 × 3 `T` (entry `(i, j)` is `t(i, j)`) from [`pair_products`].
#[inline]
pub(crate) fn pair_form(pairs: &[f64; 6], t: impl Fn(usize, usize) -> f64) -> f64 {
    let [xx, yy, pp, xy, xp, yp] = *pairs;
    t(0, 0) * xx + t(1, 1) * yy + t(2, 2) * pp + (t(0, 1) * xy + t(0, 2) * xp + t(1, 2) * yp)
}
