//! The lattice metric of any [`TaskArm`]: covariant or Euclidean edge costs over cached nodes.

use nalgebra::{SMatrix, SVector};

use super::task::{pair_form, pair_products};
use super::{
    ArmNodes, CostRule, MetricError, Node, TaskArm, TaskLattice, Tensor, certified_constant,
    scaled_length,
};
use crate::kinematics::{Covariance, Joints, Kinematics, PlanarArm, clamped_sqrt};
use crate::search::{Lattice, Metric, MetricStats};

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

impl EdgeCost {
    /// `(c, r)` of the certified lower bound `cost ≥ c·‖Δx‖_W` of this cost for an arm and Σ:
    /// `(1, r)` for the Euclidean length, the [`certified_constant`] at `r = 1` for covariant
    /// costs.
    ///
    /// # Errors
    ///
    /// [`MetricError::InvalidHeadingScale`] for a Euclidean heading (rotation) scale that is not
    /// finite and positive.
    pub fn bound<K, const N: usize, const D: usize>(
        &self,
        arm: &K,
        sigma: &Covariance<N>,
    ) -> Result<(f64, f64), MetricError>
    where
        K: Kinematics<N, D>,
    {
        match *self {
            Self::Euclidean { heading_scale } => {
                if !(heading_scale.is_finite() && heading_scale > 0.0) {
                    return Err(MetricError::InvalidHeadingScale {
                        value: heading_scale,
                    });
                }
                Ok((1.0, heading_scale))
            }
            Self::Covariant { .. } => Ok((
                certified_constant(arm, sigma, BOUND_HEADING_SCALE),
                BOUND_HEADING_SCALE,
            )),
        }
    }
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

/// An edge whose joint chord is at most this many times the least joint motion is smooth.
const SMOOTH_FACTOR: f64 = 1.5;

/// Between the two factors, an edge is a jump when the joint-space midpoint of its end
/// configurations puts the end effector farther than this fraction of the edge's length from
/// the edge's midpoint.
const MIDPOINT_DEVIATION: f64 = 0.25;

/// The heading (rotation) scale of the certified bound `c·|Δx|_W` of covariant costs, planar
/// and spatial (any positive value gives a valid bound).
const BOUND_HEADING_SCALE: f64 = 1.0;

/// An edge's task increment `d`, and for `D = 3` the products its quadratic forms take: a cached
/// planar edge evaluates up to four forms of one increment, and the planar closed forms are kept
/// bit for bit. For `D = 6` the forms are `dᵀ(T d)`, which vectorises better.
#[derive(Clone, Copy, Debug)]
struct Increment<const D: usize> {
    d: SVector<f64, D>,
    /// `[dx², dy², dφ², 2dx·dy, 2dx·dφ, 2dy·dφ]` when `D = 3`.
    pairs: [f64; 6],
}

impl<const D: usize> Increment<D> {
    #[inline]
    fn new(d: SVector<f64, D>) -> Self {
        let pairs = if D == 3 {
            pair_products(&[d[0], d[1], d[2]])
        } else {
            [0.0; 6]
        };
        Self { d, pairs }
    }

    /// `dᵀ T d`.
    #[inline]
    fn form(&self, tensor: &SMatrix<f64, D, D>) -> f64 {
        if D == 3 {
            pair_form(&self.pairs, |i, j| tensor[(i, j)])
        } else {
            (tensor * self.d).dot(&self.d)
        }
    }

    /// `sqrt(dᵀ T d)`; NaN stays NaN, so that the search reports it.
    #[inline]
    fn length(&self, tensor: &SMatrix<f64, D, D>) -> f64 {
        clamped_sqrt(self.form(tensor))
    }
}

/// The cell and edge types of an arm's lattice.
type CellOf<const N: usize, A, const D: usize> = <<A as TaskArm<N, D>>::Lattice as Lattice>::State;
type EdgeOf<const N: usize, A, const D: usize> = <<A as TaskArm<N, D>>::Lattice as Lattice>::Edge;

/// The [`Metric`] of an arm on its task lattice, planar (SE(2), the defaults) or spatial
/// ([`SpatialMetric`](super::SpatialMetric), SE(3)): an edge costs what [`EdgeCost`] says, and is
/// not traversable when either end node (or, for rules with interior points, a point inside it)
/// is unusable, when the motion along it collides with an obstacle of the table's
/// [workspace](ArmNodes::with_workspace), or, under the canonical policy, when it jumps between
/// IK branches.
///
/// Node data comes from a shared [`ArmNodes`] table, so a node is solved once however many
/// edges and heuristics ask for it; the table also keeps the counters, so copies of a metric
/// report the same work. With cached end nodes an edge costs a few tensor products
/// (tens of nanoseconds); [`CostRule::Midpoint`] and [`CostRule::GaussLegendre2`] add inverse
/// kinematics inside the edge, and are worth an [`EdgeCache`](crate::search::EdgeCache).
///
/// The [`estimate`](Metric::estimate) of an edge never exceeds its true cost. Under the
/// canonical policy, for rules without interior points, it is the edge's cost without its
/// collision test: exact on every edge whose motion is free, infinite on the edges that are
/// certain not to be traversable (an unusable end, a jump between IK branches), which lazy
/// searches then drop unevaluated. It solves the end nodes, which are cached and which a search
/// that evaluates the edge solves anyway, and defers the expensive part of an edge, its
/// collision test. Otherwise (seeded IK, whose nodes depend on the route, and the rules that
/// solve IK inside the edge) it is the certified bound `c·|Δx|_W` (the exact cost for
/// [`EdgeCost::Euclidean`]), which solves nothing and is a twelfth to a twenty-fourth of the
/// covariant cost on the paper's arms.
///
/// # Branch jumps (canonical policy)
///
/// The joint chord `‖wrap(q_b − q_a)‖_Σ` of an edge is compared with the least joint motion
/// that makes its task increment `d`, `ℓ = min(sqrt(dᵀM*_a d), sqrt(dᵀM*_b d))`. Up to `1.5 ℓ`
/// the edge is smooth; beyond `3 ℓ` its end configurations belong to different IK branches and
/// the edge is rejected (the arm would swing through a motion the cost does not see); in
/// between it is rejected when the joint-space midpoint of the two configurations puts the end
/// effector more than `|d|/4` (with `r = 1`) from the middle of the edge, as an elbow flipping
/// through a singularity does. An arm that can tell branches apart for free rejects an edge
/// between them outright ([`TaskArm::crosses_branches`]: for 3 planar links, an edge whose
/// elbow angle `q₂` changes sign). The tests are symmetric in `a` and `b`, so the lattice stays
/// undirected, and the midpoint's pose is computed only on a doubtful edge (for a planar arm,
/// after a bound and from the two nodes' Jacobians rather than by trigonometry;
/// docs/background.md, "Branch jumps").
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
#[derive(Debug)]
pub struct ArmMetric<'n, const N: usize, A = PlanarArm<N>, const D: usize = 3>
where
    A: TaskArm<N, D>,
{
    nodes: &'n ArmNodes<N, A, D>,
    cost: EdgeCost,
    /// `c` and `r` of the estimate `c·|Δx|_W`.
    bound: (f64, f64),
}

impl<const N: usize, A: TaskArm<N, D>, const D: usize> Clone for ArmMetric<'_, N, A, D> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<const N: usize, A: TaskArm<N, D>, const D: usize> Copy for ArmMetric<'_, N, A, D> {}

impl<'n, const N: usize, A, const D: usize> ArmMetric<'n, N, A, D>
where
    A: TaskArm<N, D>,
{
    /// The metric `cost` over the nodes of `nodes`.
    ///
    /// # Errors
    ///
    /// [`MetricError::InvalidHeadingScale`] for a Euclidean heading scale that is not finite and
    /// positive.
    pub fn new(nodes: &'n ArmNodes<N, A, D>, cost: EdgeCost) -> Result<Self, MetricError> {
        let bound = cost.bound(nodes.arm(), nodes.sigma())?;
        Ok(Self { nodes, cost, bound })
    }

    /// The node table.
    pub fn nodes(&self) -> &'n ArmNodes<N, A, D> {
        self.nodes
    }

    /// What edges cost.
    pub fn edge_cost(&self) -> EdgeCost {
        self.cost
    }

    /// Whether [`estimate`](Metric::estimate) is the edge's cost without its collision test:
    /// under the canonical policy, for a covariant cost without points inside the edge.
    pub fn estimates_free_space(&self) -> bool {
        // Euclidean costs are their certified bound already; rules with interior points would
        // solve inverse kinematics inside every estimated edge.
        !self.nodes.is_seeded()
            && matches!(self.cost, EdgeCost::Covariant { rule, .. } if !rule.has_interior_points())
    }

    /// `(c, r)` of the certified lower bound `cost ≥ c·|Δx|_W`, `W = diag(1, …, 1, r, …, r)`
    /// with `r` on the rotation coordinates.
    pub fn bound(&self) -> (f64, f64) {
        self.bound
    }

    /// The cost of the edge `a → b` (out of `from`, task increment `d`), once both ends are known
    /// to be usable; `chord_squared` is the squared Σ-length of its joint chord if known.
    #[inline]
    fn between(
        &self,
        from: CellOf<N, A, D>,
        a: &Node<N, D>,
        b: &Node<N, D>,
        d: &Increment<D>,
        chord_squared: Option<f64>,
    ) -> Option<f64> {
        let (tensor, rule) = match self.cost {
            EdgeCost::Euclidean { heading_scale } => {
                return Some(scaled_length(&d.d, heading_scale));
            }
            EdgeCost::Covariant { tensor, rule } => (tensor, rule),
        };
        let length = |node: &Node<N, D>| d.length(node.tensor(tensor));
        let at = |t| self.interior_length(from, a, b, d, tensor, t);
        Some(match rule {
            CostRule::LeftPoint => length(a),
            CostRule::Trapezoid => 0.5 * (length(a) + length(b)),
            CostRule::Midpoint => at(0.5)?,
            CostRule::GaussLegendre2 => {
                let offset = 0.5 / 3.0_f64.sqrt();
                0.5 * (at(0.5 - offset)? + at(0.5 + offset)?)
            }
            CostRule::JointChord => match chord_squared {
                Some(squared) => clamped_sqrt(squared),
                None => self.nodes.sigma().norm(&self.nodes.arm().step(&a.q, &b.q)),
            },
        })
    }

    /// The length under `tensor` of the edge `a → b` (out of `from`, task increment `d`) at the
    /// point a fraction `t` along it: inverse kinematics there, seeded between the ends, and its
    /// joint chord from `a` checked for a branch jump. Only the rules with interior points
    /// take it, so it is kept out of line, away from the cached rules' path.
    #[inline(never)]
    fn interior_length(
        &self,
        from: CellOf<N, A, D>,
        a: &Node<N, D>,
        b: &Node<N, D>,
        d: &Increment<D>,
        tensor: Tensor,
        t: f64,
    ) -> Option<f64> {
        let seed = a.q + self.nodes.arm().step(&a.q, &b.q) * t;
        let node = self
            .nodes
            .interior(&self.along(from, &d.d, t), &seed)
            .ok()?;
        self.smooth_chord(from, a, &node, &Increment::new(d.d * t))?;
        Some(d.length(node.tensor(tensor)))
    }

    /// The cost of `edge` from `from` to `to`.
    #[inline]
    fn evaluate(
        &self,
        from: CellOf<N, A, D>,
        to: CellOf<N, A, D>,
        edge: EdgeOf<N, A, D>,
    ) -> Option<f64> {
        let d = Increment::new(self.nodes.lattice().increment(from, edge)?);
        if self.nodes.is_seeded() {
            let a = self.nodes.settled(from).ok()?;
            let b = self.nodes.seeded_from(to, &a).ok()?;
            // What `priced` does under this policy, written out so that `priced` is inlined once.
            return self.traversable(from, &a, &b, &d, None);
        }
        let a = self.nodes.canonical(from).as_ref().ok()?;
        let b = self.nodes.canonical(to).as_ref().ok()?;
        self.priced(from, a, b, &d)
    }

    /// The cost of the edge `a → b` between two usable nodes (out of `from`, task increment
    /// `d`): `None` when it jumps between IK branches (canonical policy) or is not traversable.
    #[inline]
    fn priced(
        &self,
        from: CellOf<N, A, D>,
        a: &Node<N, D>,
        b: &Node<N, D>,
        d: &Increment<D>,
    ) -> Option<f64> {
        if self.nodes.is_seeded() {
            return self.traversable(from, a, b, d, None);
        }
        let chord_squared = self.smooth_chord(from, a, b, d)?;
        self.traversable(from, a, b, d, Some(chord_squared))
    }

    /// The cost of the edge `a → b`, or `None` if its motion collides: the collision test, the
    /// most expensive part, last.
    #[inline]
    fn traversable(
        &self,
        from: CellOf<N, A, D>,
        a: &Node<N, D>,
        b: &Node<N, D>,
        d: &Increment<D>,
        chord_squared: Option<f64>,
    ) -> Option<f64> {
        let cost = self.between(from, a, b, d, chord_squared)?;
        (!self.nodes.motion_collides(&a.q, &b.q)).then_some(cost)
    }

    /// The cost of the lattice path `cells` with the node data `nodes` at its cells (the
    /// configurations an arm executes along it; each node solved at its cell's pose), edge by
    /// edge as [`cost`](Metric::cost) prices an edge between two nodes, summed in path order;
    /// `Err` with the first edge that is not a lattice move, jumps between IK branches or is not
    /// traversable.
    #[allow(clippy::type_complexity, reason = "the edge's two cells")]
    pub(crate) fn chained_cost(
        &self,
        cells: &[CellOf<N, A, D>],
        nodes: &[Node<N, D>],
    ) -> Result<f64, (CellOf<N, A, D>, CellOf<N, A, D>)> {
        debug_assert_eq!(cells.len(), nodes.len(), "a node for each cell");
        let lattice = self.nodes.lattice();
        let mut total = 0.0;
        for (pair, ends) in cells.windows(2).zip(nodes.windows(2)) {
            let (from, to) = (pair[0], pair[1]);
            let cost = lattice
                .edge_between(from, to)
                .and_then(|edge| self.cost_between(from, edge, &ends[0], &ends[1]))
                .ok_or((from, to))?;
            total += cost;
        }
        Ok(total)
    }

    /// The cost of `edge` out of `from` between the nodes `a` (at `from`) and `b` (at the
    /// edge's other end), from this table or another on the same lattice: as
    /// [`cost`](Metric::cost) prices an edge, without counting it.
    pub(crate) fn cost_between(
        &self,
        from: CellOf<N, A, D>,
        edge: EdgeOf<N, A, D>,
        a: &Node<N, D>,
        b: &Node<N, D>,
    ) -> Option<f64> {
        let d = Increment::new(self.nodes.lattice().increment(from, edge)?);
        self.priced(from, a, b, &d)
    }

    /// The estimate of `edge` out of `from` between the canonical nodes `a` and `b` (`None`
    /// for an unusable node), under the canonical policy: the edge's cost without its collision
    /// test. Infinite when it is certain not to be traversable, whatever the collision test
    /// says: an unusable end, or a jump between IK branches.
    pub(crate) fn estimate_between(
        &self,
        from: CellOf<N, A, D>,
        edge: EdgeOf<N, A, D>,
        a: Option<&Node<N, D>>,
        b: Option<&Node<N, D>>,
    ) -> f64 {
        let (Some(d), Some(a), Some(b)) = (self.nodes.lattice().increment(from, edge), a, b) else {
            return f64::INFINITY;
        };
        let d = Increment::new(d);
        match self.smooth_chord(from, a, b, &d) {
            Some(chord) => self
                .between(from, a, b, &d, Some(chord))
                .unwrap_or(f64::INFINITY),
            None => f64::INFINITY,
        }
    }

    /// The certified bound `c·|Δx|_W` of `edge` out of `from`, which holds for every node and
    /// policy.
    pub(crate) fn certified_estimate(&self, from: CellOf<N, A, D>, edge: EdgeOf<N, A, D>) -> f64 {
        let Some(d) = self.nodes.lattice().increment(from, edge) else {
            return 0.0;
        };
        let (c, r) = self.bound;
        c * scaled_length(&d, r)
    }

    /// The pose a fraction `t` along the edge out of `from` with increment `d`.
    fn along(&self, from: CellOf<N, A, D>, d: &SVector<f64, D>, t: f64) -> A::Pose {
        A::along(&self.nodes.lattice().pose(from), d, t)
    }

    /// The squared Σ-length of the joint chord of the edge `a → b` (out of `from`, task increment
    /// `d`), or `None` when the edge jumps between IK branches.
    #[inline]
    fn smooth_chord(
        &self,
        from: CellOf<N, A, D>,
        a: &Node<N, D>,
        b: &Node<N, D>,
        d: &Increment<D>,
    ) -> Option<f64> {
        let arm = self.nodes.arm();
        if arm.crosses_branches(&a.q, &b.q) {
            return None;
        }
        // Compared squared: no square roots on the common path.
        let least = d.form(&a.m_star).min(d.form(&b.m_star));
        let step = arm.step(&a.q, &b.q);
        let chord = self.nodes.sigma().norm_squared(&step);
        if chord <= SMOOTH_FACTOR * SMOOTH_FACTOR * least {
            return Some(chord);
        }
        if chord > BRANCH_JUMP_FACTOR * BRANCH_JUMP_FACTOR * least {
            return None;
        }
        self.midpoint_follows(from, a, b, &step, d).then_some(chord)
    }

    /// For an edge whose joint chord `step` is neither clearly smooth nor clearly a jump:
    /// whether the joint-space midpoint of its end configurations puts the end effector near
    /// the middle of the edge. The arm's bound first, the pose itself only if the bound does
    /// not settle it. Kept out of line: it is the less common case, and long.
    #[inline(never)]
    fn midpoint_follows(
        &self,
        from: CellOf<N, A, D>,
        a: &Node<N, D>,
        b: &Node<N, D>,
        step: &Joints<N>,
        d: &Increment<D>,
    ) -> bool {
        let arm = self.nodes.arm();
        let limit = MIDPOINT_DEVIATION * scaled_length(&d.d, 1.0);
        if arm.midpoint_within(step, &d.d, limit, self.nodes.settings()) {
            return true;
        }
        let center = self.along(from, &d.d, 0.5);
        let middle = arm.midpoint_pose(a, b, step);
        scaled_length(&A::increment(&center, &middle), 1.0) <= limit
    }
}

impl<const N: usize, A, const D: usize> Metric<CellOf<N, A, D>, EdgeOf<N, A, D>>
    for ArmMetric<'_, N, A, D>
where
    A: TaskArm<N, D>,
{
    fn cost(
        &mut self,
        from: &CellOf<N, A, D>,
        to: &CellOf<N, A, D>,
        edge: EdgeOf<N, A, D>,
    ) -> Option<f64> {
        let cost = self.evaluate(*from, *to, edge);
        self.nodes.count_edge(*from, *to, cost);
        cost
    }

    fn estimate(&self, from: &CellOf<N, A, D>, to: &CellOf<N, A, D>, edge: EdgeOf<N, A, D>) -> f64 {
        if !self.estimates_free_space() {
            return self.certified_estimate(*from, edge);
        }
        let node = |cell: &CellOf<N, A, D>| self.nodes.canonical(*cell).as_ref().ok();
        self.estimate_between(*from, edge, node(from), node(to))
    }

    fn route_dependent(&self) -> bool {
        self.nodes.is_seeded()
    }

    fn settle(&mut self, state: &CellOf<N, A, D>, parent: Option<&CellOf<N, A, D>>) {
        if self.nodes.is_seeded() {
            // Recorded in the table; an unusable node fails the costs of its edges.
            let _ = self.nodes.settle(*state, parent.copied());
        }
    }

    fn stats(&self) -> MetricStats {
        self.nodes.stats().metric
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use super::*;
    use crate::kinematics::{Covariance, IkSettings, PlanarArm};
    use crate::kinematics::{Pose, wrap_joints};
    use crate::lattice::Se2Cell;
    use crate::lattice::Se2Lattice;
    use crate::metric::{IkPolicy, weighted_length};
    use nalgebra::Matrix3;

    /// `a.q + step / 2` by bisectors agrees with forward kinematics there, for joint steps up to
    /// half a turn each (so links that turn by more than half a turn, and the fallback near it).
    fn check<const N: usize>(links: [f64; N]) {
        let arm = PlanarArm::new(links).unwrap();
        let node = |q: Joints<N>| Node {
            q,
            jacobian: arm.jacobian(&q),
            m: Matrix3::zeros(),
            m_star: Matrix3::zeros(),
        };
        let mut state = 0x9E37_79B9_7F4A_7C15_u64;
        let mut angle = |scale: f64| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            scale * ((state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0)
        };
        for case in 0..2000 {
            let scale = [0.05, 0.5, PI][case % 3];
            let a = node(wrap_joints(&Joints::from_fn(|_, _| angle(PI))));
            let b = node(wrap_joints(&(a.q + Joints::from_fn(|_, _| angle(scale)))));
            let step = wrap_joints(&(b.q - a.q));
            let fast = arm.midpoint_pose(&a, &b, &step);
            let exact = arm.pose(&(a.q + step * 0.5));
            let error = fast.difference(&exact);
            assert!(
                error.iter().all(|e| e.abs() < 1e-12),
                "{N} links, {a:?} -> {b:?}: {fast:?} against {exact:?}"
            );
        }
    }

    /// The bound of `midpoint_within` never claims the midpoint nearer than it is, on the usable
    /// edges of every third cell of a lattice; and it settles a good share of the edges it is
    /// asked about.
    fn check_bound<const N: usize>(links: [f64; N], std_devs: [f64; N]) -> (usize, usize) {
        use crate::search::Lattice;
        let arm = PlanarArm::new(links).unwrap();
        let sigma = Covariance::from_std_devs(std_devs).unwrap();
        let lattice = Se2Lattice::around_base(arm.reach(), 0.2, 4).unwrap();
        let reference = Joints::from_fn(|j, _| if j == 0 { 0.3 } else { 0.8 });
        let policy = IkPolicy::Canonical { reference };
        let nodes = ArmNodes::new(arm, sigma, lattice, policy, IkSettings::default()).unwrap();
        let metric = ArmMetric::new(&nodes, EdgeCost::default()).unwrap();
        let lattice = nodes.lattice();
        let (mut settled, mut edges, mut successors) = (0, 0, Vec::new());
        for cell in (0..lattice.len()).step_by(3).map(|i| Se2Cell(i as u32)) {
            let Ok(a) = nodes.node(cell) else { continue };
            successors.clear();
            lattice.successors(&cell, &mut successors);
            for &(to, edge) in &successors {
                let Ok(b) = nodes.node(to) else { continue };
                let d = SVector::from(lattice.moves()[usize::from(edge)].increment);
                let step = wrap_joints(&(b.q - a.q));
                let center = metric.along(cell, &d, 0.5);
                let exact =
                    weighted_length(&center.difference(&arm.pose(&(a.q + step * 0.5))), 1.0);
                let below = exact * (1.0 - 1e-9) - 1e-12;
                assert!(
                    !arm.midpoint_within(&step, &d, below, nodes.settings()),
                    "{cell:?} -> {to:?}: bound below the deviation {exact}"
                );
                let limit = MIDPOINT_DEVIATION * scaled_length(&d, 1.0);
                edges += 1;
                settled += usize::from(arm.midpoint_within(&step, &d, limit, nodes.settings()));
            }
        }
        (settled, edges)
    }

    #[test]
    fn the_midpoint_bound_holds_and_settles_edges() {
        // 3 links: nodes in closed form (their branch test is the elbow's sign).
        check_bound([1.0, 0.8, 0.6], [1.0, 0.5, 0.25]);
        for (settled, edges) in [
            check_bound([1.0; 4], [1.0, 0.5, 0.25, 0.125]),
            check_bound([0.5; 7], [1.0, 0.7, 0.5, 0.35, 0.25, 0.18, 0.125]),
        ] {
            assert!(edges > 5000 && settled > edges / 4, "{settled} of {edges}");
        }
    }

    #[test]
    fn midpoint_pose_matches_forward_kinematics() {
        check([1.0, 0.8, 0.6]);
        check([1.0, 0.9, 0.7, 0.5]);
        check([0.5, 0.45, 0.4, 0.35, 0.3, 0.25, 0.2]);
    }

    #[test]
    fn a_path_priced_edge_by_edge_costs_what_the_search_reported() {
        use crate::search::{AStar, GoalState, Zero};
        let arm = PlanarArm::new([1.0, 0.8, 0.6]).unwrap();
        let sigma = Covariance::from_std_devs([1.0, 0.5, 0.25]).unwrap();
        let lattice = Se2Lattice::around_base(arm.reach(), 0.2, 4).unwrap();
        let policy = IkPolicy::Canonical {
            reference: Joints::from([0.5, 1.0, 0.0]),
        };
        let nodes = ArmNodes::new(arm, sigma, lattice, policy, IkSettings::default()).unwrap();
        let up = std::f64::consts::FRAC_PI_2;
        let cell = |x, y| nodes.lattice().cell_at(&Pose::new(x, y, up)).unwrap();
        let (start, goal) = (cell(1.2, 1.0), cell(-1.2, 1.0));
        for rule in [CostRule::Trapezoid, CostRule::GaussLegendre2] {
            let cost = EdgeCost::Covariant {
                tensor: Tensor::InversePullback,
                rule,
            };
            let metric = ArmMetric::new(&nodes, cost).unwrap();
            let path = AStar::new(nodes.lattice(), metric, Zero)
                .search(&start, GoalState(goal))
                .unwrap();
            let along: Vec<Node<3>> = path
                .states
                .iter()
                .map(|c| nodes.node(*c).unwrap())
                .collect();
            let priced = metric.chained_cost(&path.states, &along).unwrap();
            assert!(
                (priced - path.cost).abs() <= 1e-12 * path.cost,
                "{priced} {}",
                path.cost
            );
            // Two cells that are not neighbours are not an edge.
            let apart = [start, goal];
            let ends = [along[0], along[along.len() - 1]];
            assert_eq!(metric.chained_cost(&apart, &ends), Err((start, goal)));
        }
        // Seeded: without re-openings (a zero heuristic), the search's sum is the price of the
        // configurations chained from the start along its path, bit for bit.
        let seeded = IkPolicy::Seeded {
            start: nodes.node(start).unwrap().q,
        };
        let nodes = ArmNodes::new(
            arm,
            sigma,
            nodes.lattice().clone(),
            seeded,
            IkSettings::default(),
        )
        .unwrap();
        let metric = ArmMetric::new(&nodes, EdgeCost::default()).unwrap();
        let path = AStar::new(nodes.lattice(), metric, Zero)
            .search(&start, GoalState(goal))
            .unwrap();
        assert_eq!(path.stats.reopened, 0);
        let mut chained: Vec<Node<3>> = Vec::new();
        for cell in &path.states {
            let pose = nodes.lattice().pose(*cell);
            let node = match chained.last() {
                Some(parent) => nodes.solve_from(&pose, parent),
                None => nodes.solve(&pose, nodes.policy().joints()),
            };
            chained.push(node.unwrap());
        }
        let priced = metric.chained_cost(&path.states, &chained).unwrap();
        assert_eq!(
            priced.to_bits(),
            path.cost.to_bits(),
            "{priced} {}",
            path.cost
        );
    }
}
