//! Per-node arm data (configuration, Jacobian, tensors) for any [`TaskArm`]: computed when a
//! search first asks, then cached.

use std::cell::{Cell, OnceCell, RefCell};
use std::time::{Duration, Instant};

use nalgebra::SMatrix;

use super::{TaskArm, TaskLattice, Tensor};
use crate::collision::ArmWorkspace;
use crate::kinematics::{
    Covariance, IkSettings, Joints, KinematicsError, PlanarArm, Pose, Unusable,
    smallest_singular_value,
};
use crate::lattice::{Se2Cell, Se2Error};
use crate::search::{Lattice, MetricStats};

/// How a lattice node gets its arm configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum IkPolicy<const N: usize> {
    /// One configuration per node, whatever the route to it: the one
    /// [`PlanarArm::solve_canonical`] finds from `reference`. Edge costs are then fixed, so the lattice is a graph
    /// in the usual sense: Dijkstra, A\* and lazy searches agree, and costs can be cached. The
    /// default for planning; edges whose end configurations jump between IK branches are
    /// rejected.
    Canonical {
        /// The reference posture (the arm's start configuration is a natural choice).
        reference: Joints<N>,
    },
    /// The paper's: a node's configuration is found by Newton–Raphson seeded with its parent's
    /// configuration (the start's from `start`). A node reached by two routes can get two
    /// configurations (up to 0.04 rad apart, all of it in the self-motion), so edge costs depend
    /// on the route: A\* is no longer guaranteed optimal, and neither edge caching nor lazy search
    /// applies. Kept to replicate the paper.
    Seeded {
        /// The configuration of the arm at the start node.
        start: Joints<N>,
    },
}

impl<const N: usize> IkPolicy<N> {
    /// The configuration the policy starts from (the reference, or the start configuration).
    pub fn joints(&self) -> &Joints<N> {
        match self {
            Self::Canonical { reference } => reference,
            Self::Seeded { start } => start,
        }
    }
}

/// What a usable node knows: its configuration, the world-frame Jacobian there and the
/// task-space tensors, `D × D` (`D = 3` for a planar arm, 6 for a spatial one).
///
/// The fields an edge reads (`q`, `m`, `m_star`) come first, so that they share cache lines.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Node<const N: usize, const D: usize = 3> {
    /// The configuration, revolute joints wrapped to their range.
    pub q: Joints<N>,
    /// `M = (J⁺)ᵀΣJ⁺`.
    pub m: SMatrix<f64, D, D>,
    /// `M* = (JΣ⁻¹Jᵀ)⁻¹`.
    pub m_star: SMatrix<f64, D, D>,
    /// The world-frame Jacobian at `q`.
    pub jacobian: SMatrix<f64, D, N>,
}

impl<const N: usize, const D: usize> Node<N, D> {
    /// The tensor `T` of the given kind.
    pub fn tensor(&self, tensor: Tensor) -> &SMatrix<f64, D, D> {
        match tensor {
            Tensor::InversePullback => &self.m,
            Tensor::Submersion => &self.m_star,
        }
    }
}

impl<const N: usize> Node<N, 3> {
    /// `σ_min(J)`, the node's distance from a singularity (computed on each call: planning only
    /// needs to know that it clears [`IkSettings::min_singular_value`]).
    pub fn sigma_min(&self) -> f64 {
        smallest_singular_value(&self.jacobian)
    }
}

type Entry<const N: usize, const D: usize> = Result<Node<N, D>, Unusable>;

/// Which end of a query.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Endpoint {
    /// The start pose.
    Start,
    /// The goal pose.
    Goal,
}

impl std::fmt::Display for Endpoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Start => "start",
            Self::Goal => "goal",
        })
    }
}

/// Why a query's start or goal cannot be planned from or to: `P` is the arm's pose type and
/// `E` why a pose has no lattice cell ([`Se2Error`] in the plane).
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum QueryError<P = Pose, E = Se2Error> {
    /// The pose is not a lattice point.
    NotOnLattice {
        /// Start or goal.
        endpoint: Endpoint,
        /// Why.
        error: E,
    },
    /// The pose is a lattice point but not a usable node.
    Unusable {
        /// Start or goal.
        endpoint: Endpoint,
        /// The pose.
        pose: P,
        /// Why.
        reason: Unusable,
    },
}

impl<P, E: std::fmt::Display> QueryError<P, E> {
    /// The message, with `pose` the way the pose reads.
    pub(super) fn write(
        &self,
        f: &mut std::fmt::Formatter<'_>,
        pose: impl FnOnce(&P) -> String,
    ) -> std::fmt::Result {
        match self {
            Self::NotOnLattice { endpoint, error } => {
                write!(f, "the {endpoint} pose has no lattice cell: {error}")
            }
            Self::Unusable {
                endpoint,
                pose: at,
                reason,
            } => write!(
                f,
                "the {endpoint} pose {} cannot be a node: {reason}",
                pose(at)
            ),
        }
    }
}

impl std::fmt::Display for QueryError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.write(f, |pose| format!("{pose:.6}"))
    }
}

impl<P: std::fmt::Debug, E: std::error::Error + 'static> std::error::Error for QueryError<P, E>
where
    Self: std::fmt::Display,
{
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::NotOnLattice { error, .. } => Some(error),
            Self::Unusable { reason, .. } => Some(reason),
        }
    }
}

/// Nodes are allocated in blocks of this many cells, on first use: an SE(3) lattice has
/// millions of cells, of which a search touches a few thousand.
const BLOCK: usize = 256;

/// A slot per lattice cell, allocated a block at a time when a cell of the block is first
/// written.
#[derive(Debug)]
struct Blocks<T> {
    blocks: Vec<OnceCell<Box<[T]>>>,
    cells: usize,
}

impl<T: Default> Blocks<T> {
    fn new(cells: usize) -> Self {
        Self {
            blocks: (0..cells.div_ceil(BLOCK))
                .map(|_| OnceCell::new())
                .collect(),
            cells,
        }
    }

    /// The slot of cell `index`, its block allocated now if it was not; `None` outside the
    /// table.
    #[inline]
    fn slot(&self, index: usize) -> Option<&T> {
        if index >= self.cells {
            return None;
        }
        let block =
            self.blocks[index / BLOCK].get_or_init(|| (0..BLOCK).map(|_| T::default()).collect());
        Some(&block[index % BLOCK])
    }

    /// The slot of cell `index` if its block exists.
    #[inline]
    fn existing(&self, index: usize) -> Option<&T> {
        let block = self.blocks.get(index / BLOCK)?.get()?;
        block.get(index % BLOCK)
    }
}

/// Seeded-policy state: configurations change as the search settles nodes.
#[derive(Debug)]
struct Seeded<const N: usize, const D: usize> {
    /// The configuration of each node the search has expanded, from its parent at that time.
    settled: Blocks<Cell<Option<Entry<N, D>>>>,
    /// The configuration most recently computed for each node (what a heuristic sees).
    latest: Blocks<Cell<Option<Entry<N, D>>>>,
}

/// An arm on a task lattice: each node's configuration and tensors, computed on first use and
/// kept (canonical policy) or tracked along the search (seeded policy). One table serves every
/// [`TaskArm`]: a planar arm on the SE(2) lattice (the defaults, `ArmNodes<N>`) and a spatial arm
/// on the SE(3) lattice ([`SpatialNodes`](super::SpatialNodes), `ArmNodes<N, SpatialArm<N>, 6>`).
///
/// A node is usable if its pose passes, in this order, the reachability test, inverse
/// kinematics, the conditioning test `σ_min(J) ≥ ε`, the joint limits
/// ([`IkSettings`] has the tolerances) and, with a [workspace](Self::with_workspace), the
/// collision test; an unusable node remembers why ([`Unusable`]). Metrics and heuristics share
/// one table by reference, so a node solved for an edge cost is not solved again for the
/// heuristic.
///
/// Memory: one entry (about `8·(N + DN + 2D² + 4)` bytes; for a planar arm, `8·(4N + 22)`) per
/// cell, allocated in blocks of 256 cells when a search first touches one (twice that under the
/// seeded policy).
///
/// # Example
///
/// ```
/// use covplan::kinematics::{Covariance, IkSettings, Joints, PlanarArm, Pose};
/// use covplan::lattice::Se2Lattice;
/// use covplan::metric::{ArmNodes, IkPolicy};
///
/// let arm = PlanarArm::new([1.0, 0.8, 0.6])?;
/// let sigma = Covariance::from_std_devs([1.0, 0.5, 0.25])?;
/// let lattice = Se2Lattice::around_base(arm.reach(), 0.1, 4)?;
/// let policy = IkPolicy::Canonical { reference: Joints::from([0.5, 1.0, 0.0]) };
/// let nodes = ArmNodes::new(arm, sigma, lattice, policy, IkSettings::default())?;
/// let cell = nodes.lattice().cell_at(&Pose::new(1.2, 1.0, std::f64::consts::FRAC_PI_2))?;
/// let node = nodes.node(cell)?;
/// let reached = arm.pose(&node.q);
/// assert!((reached.x - 1.2).abs() < 1e-9 && (reached.y - 1.0).abs() < 1e-9);
/// assert!(nodes.node(nodes.lattice().cell_at(&Pose::new(2.4, 2.4, 0.0))?).is_err());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct ArmNodes<const N: usize, A = PlanarArm<N>, const D: usize = 3>
where
    A: TaskArm<N, D>,
{
    arm: A,
    sigma: Covariance<N>,
    lattice: A::Lattice,
    policy: IkPolicy<N>,
    /// The policy's configuration as the reference of canonical IK.
    reference: A::Reference,
    settings: IkSettings,
    canonical: Blocks<OnceCell<Entry<N, D>>>,
    seeded: Seeded<N, D>,
    stats: Cell<ArmStats>,
    /// Kept apart from `stats`: counted on every edge, where copying the whole struct in and out
    /// of its cell would cost more than the count.
    node_cache_hits: Cell<u64>,
    /// Edge costs computed by the metrics over this table (any number of copies of them).
    edge_computations: Cell<u64>,
    /// The entry of a cell that is not in the lattice.
    foreign: Entry<N, D>,
    /// Obstacles and the collision model, if any.
    workspace: Option<A::Workspace>,
    /// Every edge cost computed, when asked to keep them.
    edge_log: Option<RefCell<Vec<EvaluatedEdge<CellOf<N, A, D>>>>>,
}

/// The cell type of an arm's lattice.
type CellOf<const N: usize, A, const D: usize> =
    <<A as TaskArm<N, D>>::Lattice as crate::search::Lattice>::State;

/// An edge whose true cost a metric over an [`ArmNodes`] table computed (see
/// [`ArmNodes::recording_edges`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EvaluatedEdge<C = Se2Cell> {
    /// Its source.
    pub from: C,
    /// Its target.
    pub to: C,
    /// Its cost; `None` when it is not traversable.
    pub cost: Option<f64>,
}

/// The work done by the metrics over an [`ArmNodes`] table: the counters every metric has, and
/// the arm's own (inverse kinematics, collision checks).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[non_exhaustive]
pub struct ArmStats {
    /// Nodes and edges computed and answered from caches, and the time the nodes took.
    #[cfg_attr(feature = "serde", serde(flatten))]
    pub metric: MetricStats,
    /// Inverse-kinematics solves, nodes and points inside edges alike.
    pub ik_calls: u64,
    /// Configurations tested for collision, at nodes and along edges.
    pub collision_checks: u64,
    /// Edges found not traversable because the motion along them collides (nodes that collide
    /// are not counted here: they are unusable, and so are their edges).
    pub colliding_edges: u64,
    /// Time spent in collision tests (not included in `metric.evaluation_time`).
    #[cfg_attr(
        feature = "serde",
        serde(
            rename = "collision_time_seconds",
            serialize_with = "crate::search::seconds"
        )
    )]
    pub collision_time: Duration,
}

impl ArmStats {
    /// The work of two tables together.
    #[must_use]
    pub fn plus(&self, other: &Self) -> Self {
        Self {
            metric: self.metric.plus(&other.metric),
            ik_calls: self.ik_calls + other.ik_calls,
            collision_checks: self.collision_checks + other.collision_checks,
            colliding_edges: self.colliding_edges + other.colliding_edges,
            collision_time: self.collision_time + other.collision_time,
        }
    }

    /// The work done since `earlier`, a snapshot of the same table.
    #[must_use]
    pub fn since(&self, earlier: &Self) -> Self {
        Self {
            metric: self.metric.since(&earlier.metric),
            ik_calls: self.ik_calls - earlier.ik_calls,
            collision_checks: self.collision_checks - earlier.collision_checks,
            colliding_edges: self.colliding_edges - earlier.colliding_edges,
            collision_time: self.collision_time.saturating_sub(earlier.collision_time),
        }
    }
}

impl<const N: usize, A, const D: usize> ArmNodes<N, A, D>
where
    A: TaskArm<N, D>,
{
    /// The node table of `arm` with joint covariance `sigma` on `lattice`.
    ///
    /// # Errors
    ///
    /// [`KinematicsError::TooFewLinksToPlan`] (planar) or
    /// [`KinematicsError::TooFewJointsForPoses`] for an arm of fewer joints than task coordinates
    /// ([`TaskArm::FEWEST_JOINTS`]), [`KinematicsError::NonFiniteJoints`] when the policy's
    /// configuration has a NaN or infinite angle, [`KinematicsError::InvalidIkSettings`] for
    /// settings out of range.
    pub fn new(
        arm: A,
        sigma: Covariance<N>,
        lattice: A::Lattice,
        policy: IkPolicy<N>,
        settings: IkSettings,
    ) -> Result<Self, KinematicsError> {
        if N < A::FEWEST_JOINTS {
            return Err(if D == 3 {
                KinematicsError::TooFewLinksToPlan { links: N }
            } else {
                KinematicsError::TooFewJointsForPoses {
                    joints: N,
                    coordinates: D,
                }
            });
        }
        settings.validate()?;
        if let Some((joint, &value)) = policy
            .joints()
            .iter()
            .enumerate()
            .find(|(_, a)| !a.is_finite())
        {
            return Err(KinematicsError::NonFiniteJoints { joint, value });
        }
        let cells = lattice.cell_count();
        let (canonical, seeded) = match policy {
            IkPolicy::Canonical { .. } => (cells, 0),
            IkPolicy::Seeded { .. } => (0, cells),
        };
        Ok(Self {
            reference: arm.reference(policy.joints()),
            arm,
            sigma,
            lattice,
            policy,
            settings,
            canonical: Blocks::new(canonical),
            seeded: Seeded {
                settled: Blocks::new(seeded),
                latest: Blocks::new(seeded),
            },
            stats: Cell::new(ArmStats::default()),
            node_cache_hits: Cell::new(0),
            edge_computations: Cell::new(0),
            foreign: Err(Unusable::NotACell {
                index: u32::MAX,
                cells,
            }),
            workspace: None,
            edge_log: None,
        })
    }

    /// Keeps every edge cost the metrics over this table compute, for
    /// [`evaluated_edges`](Self::evaluated_edges): the graph a search actually paid for, to
    /// export or check.
    #[must_use]
    pub fn recording_edges(mut self) -> Self {
        self.edge_log = Some(RefCell::new(Vec::new()));
        self
    }

    /// The edge costs computed so far, in the order they were computed (an edge computed twice
    /// appears twice); empty unless the table is [`recording_edges`](Self::recording_edges).
    pub fn evaluated_edges(&self) -> Vec<EvaluatedEdge<CellOf<N, A, D>>> {
        self.edge_log
            .as_ref()
            .map(|log| log.borrow().clone())
            .unwrap_or_default()
    }

    /// Counts an edge cost computed by a metric over this table, and keeps it if recording.
    pub(crate) fn count_edge(&self, from: CellOf<N, A, D>, to: CellOf<N, A, D>, cost: Option<f64>) {
        self.edge_computations.set(self.edge_computations.get() + 1);
        if let Some(log) = &self.edge_log {
            log.borrow_mut().push(EvaluatedEdge { from, to, cost });
        }
    }

    /// Puts the arm among obstacles: a node whose configuration collides is unusable
    /// ([`Unusable::Collision`]), and an edge whose motion collides is not traversable (see
    /// [`collision`](crate::collision) for how motions are checked). The tests are counted in
    /// [`ArmStats::collision_checks`] and [`ArmStats::collision_time`]. A workspace in
    /// which nothing [can collide](ArmWorkspace::can_collide) is dropped, so costs nothing.
    /// Nodes solved before are forgotten, to be solved again among the obstacles.
    #[must_use]
    pub fn with_workspace(mut self, workspace: A::Workspace) -> Self {
        self.workspace = workspace.can_collide().then_some(workspace);
        self.canonical = Blocks::new(self.canonical.cells);
        self.seeded = Seeded {
            settled: Blocks::new(self.seeded.settled.cells),
            latest: Blocks::new(self.seeded.latest.cells),
        };
        self
    }

    /// The obstacles, if any can collide.
    pub fn workspace(&self) -> Option<&A::Workspace> {
        self.workspace.as_ref()
    }

    /// Whether the motion from `a` to `b` (joints along the straight joint-space segment between
    /// them) collides; `false` without a workspace.
    pub(crate) fn motion_collides(&self, a: &Joints<N>, b: &Joints<N>) -> bool {
        let Some(workspace) = &self.workspace else {
            return false;
        };
        let started = Instant::now();
        let (contact, checked) = workspace.motion_collision(&self.arm, a, b);
        self.count(|s| {
            s.collision_checks += u64::from(checked);
            s.colliding_edges += u64::from(contact.is_some());
            s.collision_time += started.elapsed();
        });
        contact.is_some()
    }

    /// The arm.
    pub fn arm(&self) -> &A {
        &self.arm
    }

    /// The joint covariance Σ.
    pub fn sigma(&self) -> &Covariance<N> {
        &self.sigma
    }

    /// The lattice.
    pub fn lattice(&self) -> &A::Lattice {
        &self.lattice
    }

    /// The IK policy.
    pub fn policy(&self) -> &IkPolicy<N> {
        &self.policy
    }

    /// The IK settings.
    pub fn settings(&self) -> &IkSettings {
        &self.settings
    }

    /// Whether node configurations depend on the route (the seeded policy).
    pub fn is_seeded(&self) -> bool {
        matches!(self.policy, IkPolicy::Seeded { .. })
    }

    /// The counters: node computations and cache hits, IK calls and the time they took,
    /// collision checks.
    pub fn stats(&self) -> ArmStats {
        let mut stats = self.stats.get();
        stats.metric.node_cache_hits = self.node_cache_hits.get();
        stats.metric.edge_computations = self.edge_computations.get();
        stats
    }

    /// The cells of a query's start and goal poses, after checking that both are lattice points
    /// and usable nodes: what a planner should call before searching, so that a bad pose is an
    /// error that says what is wrong with it rather than a search that finds no path.
    ///
    /// The start is checked under the policy (seeded: from the start configuration); the goal
    /// under canonical IK from the policy's configuration (a seeded search may reach it with
    /// another configuration).
    ///
    /// # Errors
    ///
    /// [`QueryError`] naming the endpoint: not a lattice point (with the nearest one), or not
    /// usable (out of reach, singular, outside the joint limits, colliding).
    #[allow(
        clippy::type_complexity,
        reason = "the arm's pose and lattice error, spelt out"
    )]
    pub fn query(
        &self,
        start: &A::Pose,
        goal: &A::Pose,
    ) -> Result<
        (CellOf<N, A, D>, CellOf<N, A, D>),
        QueryError<A::Pose, <A::Lattice as TaskLattice<D>>::Error>,
    > {
        let cell = |endpoint, pose: &A::Pose| {
            self.lattice
                .cell_at(pose)
                .map_err(|error| QueryError::NotOnLattice { endpoint, error })
        };
        let (start_cell, goal_cell) = (cell(Endpoint::Start, start)?, cell(Endpoint::Goal, goal)?);
        let unusable = |endpoint, pose: A::Pose| {
            move |reason| QueryError::Unusable {
                endpoint,
                pose,
                reason,
            }
        };
        if self.is_seeded() {
            self.solve(&self.lattice.pose(start_cell), self.policy.joints())
                .map_err(unusable(Endpoint::Start, *start))?;
            let pose = self.lattice.pose(goal_cell);
            // Not its collision test: the configuration a seeded search reaches may differ.
            self.configure(&pose, self.policy.joints(), None, false)
                .map_err(unusable(Endpoint::Goal, *goal))?;
        } else {
            self.node(start_cell)
                .map_err(unusable(Endpoint::Start, *start))?;
            self.node(goal_cell)
                .map_err(unusable(Endpoint::Goal, *goal))?;
        }
        Ok((start_cell, goal_cell))
    }

    /// The node data of `cell`.
    ///
    /// Canonical policy: the node's one configuration (computed now if it was not yet). Seeded
    /// policy: the configuration most recently computed for it during a search, or, for a node
    /// not met yet, the one Newton–Raphson reaches from the start configuration.
    ///
    /// # Errors
    ///
    /// The [`Unusable`] reason when the node is not usable.
    pub fn node(&self, cell: CellOf<N, A, D>) -> Result<Node<N, D>, Unusable> {
        let index = self.index(cell)?;
        if !self.is_seeded() {
            return *self.canonical(cell);
        }
        let latest = self.seeded.latest.existing(index).and_then(Cell::get);
        latest.unwrap_or_else(|| self.solve(&self.lattice.pose(cell), self.policy.joints()))
    }

    /// The dense index of a cell of the lattice.
    fn index(&self, cell: CellOf<N, A, D>) -> Result<usize, Unusable> {
        self.lattice.index_of(&cell).ok_or(Unusable::NotACell {
            index: A::Lattice::number(cell),
            cells: self.lattice.cell_count(),
        })
    }

    /// The canonical node of `cell`, computed on first use.
    #[inline]
    pub(crate) fn canonical(&self, cell: CellOf<N, A, D>) -> &Entry<N, D> {
        let Some(slot) = self
            .lattice
            .index_of(&cell)
            .and_then(|index| self.canonical.slot(index))
        else {
            return &self.foreign;
        };
        if let Some(entry) = slot.get() {
            self.node_cache_hits.set(self.node_cache_hits.get() + 1);
            return entry;
        }
        slot.get_or_init(|| self.solve(&self.lattice.pose(cell), self.policy.joints()))
    }

    /// Seeded policy: records (and returns) the configuration of `cell` as the search expands
    /// it, found from `parent`'s settled configuration (from the start configuration for `None`).
    pub(crate) fn settle(
        &self,
        cell: CellOf<N, A, D>,
        parent: Option<CellOf<N, A, D>>,
    ) -> Entry<N, D> {
        let index = self.index(cell)?;
        let pose = self.lattice.pose(cell);
        let entry = match parent.and_then(|p| self.settled(p).ok()) {
            Some(node) => self.solve_from(&pose, &node),
            None => self.solve(&pose, self.policy.joints()),
        };
        for table in [&self.seeded.settled, &self.seeded.latest] {
            if let Some(slot) = table.slot(index) {
                slot.set(Some(entry));
            }
        }
        entry
    }

    /// Seeded policy: the settled node of `cell`, settled from the start configuration if the
    /// search has not settled it.
    pub(crate) fn settled(&self, cell: CellOf<N, A, D>) -> Entry<N, D> {
        let index = self.index(cell)?;
        let settled = self.seeded.settled.existing(index).and_then(Cell::get);
        settled.unwrap_or_else(|| self.settle(cell, None))
    }

    /// Seeded policy: the configuration of `cell` reached from `from`, remembered as its latest.
    pub(crate) fn seeded_from(&self, cell: CellOf<N, A, D>, from: &Node<N, D>) -> Entry<N, D> {
        let index = self.index(cell)?;
        let entry = self.solve_from(&self.lattice.pose(cell), from);
        if let Some(slot) = self.seeded.latest.slot(index) {
            slot.set(Some(entry));
        }
        entry
    }

    /// The node data of a pose inside an edge: Newton–Raphson seeded with `seed` (the end
    /// configurations interpolated to the point, so that the point stays on their branch), under
    /// either policy. Counted as an IK call, not a node.
    pub(crate) fn interior(&self, pose: &A::Pose, seed: &Joints<N>) -> Entry<N, D> {
        let started = Instant::now();
        let entry = self.configure(pose, seed, None, true);
        self.count(|s| {
            s.ik_calls += 1;
            s.metric.evaluation_time += started.elapsed();
        });
        entry
    }

    /// The node data of `pose` computed now, not cached: inverse kinematics by the policy (from
    /// `seed` under the seeded policy; canonical IK ignores it), the conditioning test, the
    /// joint limits, both tensors and the collision test. What a new node costs; counted as a node computation.
    ///
    /// # Errors
    ///
    /// The [`Unusable`] reason when the pose is not a usable node.
    pub fn solve(&self, pose: &A::Pose, seed: &Joints<N>) -> Result<Node<N, D>, Unusable> {
        self.solve_node(pose, seed, None)
    }

    /// [`solve`](Self::solve) seeded from a neighbouring node, as the seeded policy solves each
    /// successor from its parent: Newton–Raphson starts from the node's configuration and
    /// Jacobian, which may save it one evaluation of forward kinematics.
    ///
    /// # Errors
    ///
    /// The [`Unusable`] reason when the pose is not a usable node.
    pub fn solve_from(&self, pose: &A::Pose, from: &Node<N, D>) -> Result<Node<N, D>, Unusable> {
        self.solve_node(pose, &from.q, Some(&from.jacobian))
    }

    /// What [`solve`](Self::solve) and [`solve_from`](Self::solve_from) share: the node
    /// configured and timed, the collision test, the counters.
    fn solve_node(
        &self,
        pose: &A::Pose,
        seed: &Joints<N>,
        seed_jacobian: Option<&SMatrix<f64, D, N>>,
    ) -> Result<Node<N, D>, Unusable> {
        let started = Instant::now();
        let entry = self.configure(pose, seed, seed_jacobian, self.is_seeded());
        self.count(|s| {
            s.metric.node_computations += 1;
            s.ik_calls += 1;
            s.metric.evaluation_time += started.elapsed();
        });
        self.collision_free(entry?)
    }

    /// `node`, unless its configuration collides (the test timed and counted).
    fn collision_free(&self, node: Node<N, D>) -> Result<Node<N, D>, Unusable> {
        let Some(workspace) = &self.workspace else {
            return Ok(node);
        };
        let started = Instant::now();
        let contact = workspace.collision(&self.arm, &node.q);
        self.count(|s| {
            s.collision_checks += 1;
            s.collision_time += started.elapsed();
        });
        match contact {
            Some(contact) => Err(Unusable::Collision { contact }),
            None => Ok(node),
        }
    }

    /// IK (seeded from `seed`, with its Jacobian if known, or canonical from the policy's
    /// reference), conditioning, limits, tensors.
    fn configure(
        &self,
        pose: &A::Pose,
        seed: &Joints<N>,
        seed_jacobian: Option<&SMatrix<f64, D, N>>,
        seeded: bool,
    ) -> Entry<N, D> {
        let (q, jacobian) = if seeded {
            self.arm
                .seeded_solution(pose, seed, seed_jacobian, &self.settings)?
        } else {
            self.arm
                .canonical_solution(pose, &self.reference, &self.sigma, &self.settings)?
        };
        let tensors = self
            .arm
            .node_tensors(&q, &jacobian, &self.sigma, &self.settings)?;
        Ok(Node {
            q,
            jacobian,
            m: tensors.m,
            m_star: tensors.m_star,
        })
    }

    fn count(&self, update: impl FnOnce(&mut ArmStats)) {
        let mut stats = self.stats.get();
        update(&mut stats);
        self.stats.set(stats);
    }
}
