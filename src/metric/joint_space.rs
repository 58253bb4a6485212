//! Planning in joint space: a query on a [`JointLattice`] that ends on the goal pose's
//! self-motion set, the Σ-length of its straight joint steps with collisions checked lazily, and
//! the admissible distance to the goal set.

use std::time::Instant;

use super::{ArmStats, certified_bound_constant, weighted_length};
use crate::collision::Workspace;
use crate::kinematics::{Covariance, Joints, KinematicsError, PlanarArm, Pose, Turns, wrap_angle};
use crate::lattice::{JointCell, JointLattice, JointStep};
use crate::search::{Admissibility, Heuristic, Lattice, Metric, MetricStats};

/// A state of a [`JointQuery`]: a lattice cell, or the goal.
///
/// The goal is the goal pose's self-motion set: a cell reaches it by one exact step, the
/// [connection](JointQuery::connection), to a configuration whose end effector is at the pose.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum JointNode {
    /// A cell of the lattice.
    Cell(JointCell),
    /// The goal pose, reached.
    Goal,
}

/// An edge of a [`JointQuery`]: a lattice step, or the connection to the goal.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum JointEdge {
    /// A step of the lattice.
    Step(JointStep),
    /// The straight joint motion from a cell to its connection.
    Connect,
}

/// A joint-space query: the lattice, the arm and the goal pose, as a [`Lattice`] whose states
/// are the cells and the goal ([`JointNode`]).
///
/// A cell connects to the goal when a configuration `g` of the goal's self-motion set lies in
/// the block of its neighbours: the cell's first `N − 3` joints kept, the last three solved in
/// closed form ([`PlanarArm::complete`]), each of them within one step `h` of the cell's angle
/// (and within the limits). For 3 links every configuration of the set is within a step of
/// some cell, so none of it is lost. For more links the connected configurations are those
/// whose first `N − 3` joints are lattice angles, a grid over the set that the lattice's
/// resolution refines (the shortcuts then reach the rest: [`shortcut`](crate::planner::shortcut)).
/// The motion ends at `g` exactly, so a plan reaches the goal pose to rounding.
#[derive(Clone, Copy, Debug)]
pub struct JointQuery<'a, const N: usize> {
    lattice: &'a JointLattice<N>,
    arm: &'a PlanarArm<N>,
    sigma: &'a Covariance<N>,
    goal: Pose,
}

impl<'a, const N: usize> JointQuery<'a, N> {
    /// The query to `goal` on `lattice` for `arm`, connections chosen nearest under `sigma`.
    ///
    /// # Errors
    ///
    /// [`KinematicsError::TooFewLinksToPlan`] for fewer than 3 links (a pose then has no
    /// self-motion set to connect to), [`KinematicsError::NonFinitePose`] for a goal that is not
    /// finite,
    /// [`KinematicsError::Unusable`] for one out of the arm's reach.
    pub fn new(
        lattice: &'a JointLattice<N>,
        arm: &'a PlanarArm<N>,
        sigma: &'a Covariance<N>,
        goal: Pose,
    ) -> Result<Self, KinematicsError> {
        if N < 3 {
            return Err(KinematicsError::TooFewLinksToPlan { links: N });
        }
        if !goal.is_finite() {
            return Err(KinematicsError::NonFinitePose { pose: goal });
        }
        arm.reachability(&goal)
            .map_err(|reason| KinematicsError::Unusable { pose: goal, reason })?;
        Ok(Self {
            lattice,
            arm,
            sigma,
            goal,
        })
    }

    /// The lattice.
    pub fn lattice(&self) -> &'a JointLattice<N> {
        self.lattice
    }

    /// The arm.
    pub fn arm(&self) -> &'a PlanarArm<N> {
        self.arm
    }

    /// The goal pose.
    pub fn goal(&self) -> Pose {
        self.goal
    }

    /// The configuration of `state`: a cell's (wrapped), or `None` for the goal.
    pub fn joints(&self, state: JointNode) -> Option<Joints<N>> {
        match state {
            JointNode::Cell(cell) => Some(self.lattice.joints(cell)),
            JointNode::Goal => None,
        }
    }

    /// Where `cell` connects to the goal: the configuration of the goal's self-motion set
    /// within a step of it (the nearer in Σ of the two bends), written as the cell's
    /// configuration plus the motion to it, so that a joint turning past ±π is not wrapped
    /// back. `None` if no such configuration is within a step and the limits.
    pub fn connection(&self, cell: JointCell) -> Option<Joints<N>> {
        let q = self.lattice.joints(cell);
        let reach = self.lattice.step() * (1.0 + 1e-12);
        let limits = self.arm.limits();
        let mut best: Option<(f64, Joints<N>)> = None;
        for g in self
            .arm
            .complete(&self.goal, &q.as_slice()[..N - 3])
            .into_iter()
            .flatten()
        {
            let motion =
                Joints::<N>::from_fn(|joint, _| self.lattice.difference(joint, q[joint], g[joint]));
            if motion.iter().any(|m| m.abs() > reach)
                || limits.is_some_and(|limits| limits.check(&g).is_err())
            {
                continue;
            }
            let length = self.sigma.norm_squared(&motion);
            if best.is_none_or(|(shortest, _)| length < shortest) {
                best = Some((length, q + motion));
            }
        }
        best.map(|(_, end)| end)
    }

    /// Every cell that connects to the goal, with the Σ-length of its connection: for each
    /// setting of the first `N − 3` joints on the lattice, the goal's configurations there, and
    /// the cells within a step of them. `None` if there are more than `most` settings.
    pub fn goal_cells(&self, most: usize) -> Option<Vec<(JointCell, f64)>> {
        let lattice = self.lattice;
        let size = lattice.size();
        let settings: usize = size[..N - 3].iter().map(|&n| n as usize).product();
        if settings > most {
            return None;
        }
        let mut cells = Vec::new();
        let mut coords = [0_u32; N];
        let mut free = [0.0; N];
        for setting in 0..settings {
            let mut rest = setting;
            for joint in 0..N - 3 {
                coords[joint] = (rest % size[joint] as usize) as u32;
                rest /= size[joint] as usize;
                free[joint] = lattice.angle(joint, coords[joint]);
            }
            for g in self
                .arm
                .complete(&self.goal, &free[..N - 3])
                .into_iter()
                .flatten()
            {
                // The coordinates within a step of g's angle in each of the last three joints:
                // up to three, when g's angle is a lattice angle. `connection` then keeps those
                // it connects.
                let near: [Vec<u32>; 3] = std::array::from_fn(|k| {
                    let joint = N - 3 + k;
                    let position = lattice.position(joint, g[joint]);
                    let (n, wraps) = (i64::from(size[joint]), lattice.wraps(joint));
                    let (low, high) = (
                        (position - 1.0 - 1e-9).ceil(),
                        (position + 1.0 + 1e-9).floor(),
                    );
                    (low as i64..=high as i64)
                        .filter_map(|c| match c {
                            c if (0..n).contains(&c) => Some(c),
                            c if wraps => Some(c.rem_euclid(n)),
                            _ => None,
                        })
                        .map(|c| c as u32)
                        .collect()
                });
                for &a in &near[0] {
                    for &b in &near[1] {
                        for &c in &near[2] {
                            coords[N - 3..].copy_from_slice(&[a, b, c]);
                            let Some(cell) = lattice.cell(coords) else {
                                continue;
                            };
                            if let Some(end) = self.connection(cell) {
                                let length = self.sigma.norm(&(end - lattice.joints(cell)));
                                cells.push((cell, length));
                            }
                        }
                    }
                }
            }
        }
        cells.sort_by_key(|&(cell, _)| cell);
        cells.dedup_by_key(|&mut (cell, _)| cell);
        Some(cells)
    }
}

impl<const N: usize> Lattice for JointQuery<'_, N> {
    type State = JointNode;
    type Edge = JointEdge;

    fn successors(&self, state: &JointNode, out: &mut Vec<(JointNode, JointEdge)>) {
        let JointNode::Cell(cell) = *state else {
            return;
        };
        self.lattice.for_each_successor(cell, |to, step| {
            out.push((JointNode::Cell(to), JointEdge::Step(step)));
        });
        if self.connection(cell).is_some() {
            out.push((JointNode::Goal, JointEdge::Connect));
        }
    }

    fn index_count(&self) -> Option<usize> {
        Some(self.lattice.len() + 1)
    }

    fn index_of(&self, state: &JointNode) -> Option<usize> {
        match state {
            JointNode::Cell(cell) => self.lattice.index_of(cell),
            JointNode::Goal => Some(self.lattice.len()),
        }
    }

    fn state_at(&self, index: usize) -> Option<JointNode> {
        match index.cmp(&self.lattice.len()) {
            std::cmp::Ordering::Less => self.lattice.state_at(index).map(JointNode::Cell),
            std::cmp::Ordering::Equal => Some(JointNode::Goal),
            std::cmp::Ordering::Greater => None,
        }
    }
}

/// Cells a page of [`CellChecks`] holds.
const PAGE: usize = 4096;

/// What the collision test said of each cell, kept by dense index in pages allocated as the
/// search reaches them: 0 not tested, 1 free, 2 in collision.
#[derive(Clone, Debug, Default)]
struct CellChecks {
    pages: Vec<Option<Box<[u8; PAGE]>>>,
}

impl CellChecks {
    fn get(&self, index: usize) -> u8 {
        self.pages
            .get(index / PAGE)
            .and_then(Option::as_ref)
            .map_or(0, |page| page[index % PAGE])
    }

    fn set(&mut self, index: usize, value: u8) {
        let number = index / PAGE;
        if self.pages.len() <= number {
            self.pages.resize_with(number + 1, || None);
        }
        self.pages[number].get_or_insert_with(|| Box::new([0; PAGE]))[index % PAGE] = value;
    }
}

/// The [`Metric`] of a [`JointQuery`]: a step costs the Σ-length `sqrt(ΔqᵀΣΔq)` of its straight
/// joint motion, exactly, and is not traversable if the arm collides at its end cell or along
/// it ([`Workspace::motion_collision`], no contact missed).
///
/// The Σ-length is known before any collision test, so it is the [estimate](Metric::estimate)
/// too: a lazy search ([`LraStar`](crate::search::LraStar)) orders its work by exact costs and
/// pays only for the collision tests of the edges it must. Cells' tests are kept, edges' are
/// not (a search evaluates an edge once from each end at most).
#[derive(Clone, Debug)]
pub struct JointMetric<'a, const N: usize> {
    query: JointQuery<'a, N>,
    workspace: Option<&'a Workspace>,
    /// The Σ-length of each lattice step, by its number.
    lengths: Vec<f64>,
    checks: CellChecks,
    stats: ArmStats,
}

impl<'a, const N: usize> JointMetric<'a, N> {
    /// The metric of `query` among `workspace`'s obstacles.
    pub fn new(query: JointQuery<'a, N>, workspace: &'a Workspace) -> Self {
        let lattice = query.lattice();
        let lengths = (0..lattice.offsets().len())
            .map(|number| {
                query
                    .sigma
                    .norm(&lattice.increment(JointStep(number as u16)))
            })
            .collect();
        Self {
            query,
            workspace: workspace.can_collide().then_some(workspace),
            lengths,
            checks: CellChecks::default(),
            stats: ArmStats::default(),
        }
    }

    /// The query.
    pub fn query(&self) -> &JointQuery<'a, N> {
        &self.query
    }

    /// The work done so far: collision tests, and the connections priced (counted as IK calls).
    pub fn arm_stats(&self) -> ArmStats {
        ArmStats {
            metric: self.stats(),
            ..self.stats
        }
    }

    /// Whether the arm is free of collision at `cell` (tested once, then remembered).
    pub fn is_free(&mut self, cell: JointCell) -> bool {
        let Some(workspace) = self.workspace else {
            return true;
        };
        let index = cell.0 as usize;
        match self.checks.get(index) {
            0 => {}
            known => {
                self.stats.metric.node_cache_hits += 1;
                return known == 1;
            }
        }
        let clock = Instant::now();
        let q = self.query.lattice().joints(cell);
        let free = workspace.collision(self.query.arm(), &q).is_none();
        self.stats.collision_time += clock.elapsed();
        self.stats.collision_checks += 1;
        self.stats.metric.node_computations += 1;
        self.checks.set(index, if free { 1 } else { 2 });
        free
    }

    /// Whether the motion from `from` to `to` is free of collision, `to` itself tested only if
    /// `test_end` (a cell's test is kept by [`is_free`](Self::is_free); a connection's end is
    /// not a cell).
    fn motion_is_free(&mut self, from: &Joints<N>, to: &Joints<N>, test_end: bool) -> bool {
        let Some(workspace) = self.workspace else {
            return true;
        };
        let clock = Instant::now();
        let arm = self.query.arm();
        let mut free = true;
        if test_end {
            self.stats.collision_checks += 1;
            free = workspace.collision(arm, to).is_none();
        }
        if free {
            let (contact, checked) = workspace.motion_collision(arm, from, to);
            self.stats.collision_checks += u64::from(checked);
            free = contact.is_none();
            if !free {
                self.stats.colliding_edges += 1;
            }
        }
        self.stats.collision_time += clock.elapsed();
        free
    }
}

impl<const N: usize> Metric<JointNode, JointEdge> for JointMetric<'_, N> {
    fn cost(&mut self, from: &JointNode, to: &JointNode, edge: JointEdge) -> Option<f64> {
        let JointNode::Cell(cell) = *from else {
            return None;
        };
        self.stats.metric.edge_computations += 1;
        let lattice = self.query.lattice();
        match (edge, *to) {
            (JointEdge::Step(step), JointNode::Cell(next)) => {
                if !self.is_free(next) {
                    return None;
                }
                let (a, b) = (lattice.joints(cell), lattice.joints(next));
                self.motion_is_free(&a, &b, false)
                    .then(|| self.lengths[usize::from(step.0)])
            }
            (JointEdge::Connect, JointNode::Goal) => {
                self.stats.ik_calls += 1;
                let end = self.query.connection(cell)?;
                let q = lattice.joints(cell);
                self.motion_is_free(&q, &end, true)
                    .then(|| self.query.sigma.norm(&(end - q)))
            }
            _ => None,
        }
    }

    fn estimate(&self, from: &JointNode, _to: &JointNode, edge: JointEdge) -> f64 {
        match (edge, *from) {
            (JointEdge::Step(step), _) => self.lengths[usize::from(step.0)],
            (JointEdge::Connect, JointNode::Cell(cell)) => {
                self.query.connection(cell).map_or(0.0, |end| {
                    self.query
                        .sigma
                        .norm(&(end - self.query.lattice().joints(cell)))
                })
            }
            (JointEdge::Connect, JointNode::Goal) => 0.0,
        }
    }

    fn stats(&self) -> MetricStats {
        self.stats.metric
    }
}

/// The least cost from a cell to the goal on the lattice without obstacles: over the cells
/// that connect to the goal ([`JointQuery::goal_cells`]), the lattice distance to the cell plus
/// its connection. **Consistent**: the lattice distance obeys the triangle inequality and is
/// exactly the cost of a single step.
///
/// The lattice distance `F(Δ)` is the least cost of a sum of steps that makes `Δ`:
/// - with a diagonal `Σ = diag(w)`, a step through the joints `S` costs `h·sqrt(Σ_{i∈S} wᵢ)`, a
///   submodular function of `S`, so `F` is its Lovász extension: with `|Δ|` sorted down,
///   `F = Σ_k (|Δ|₍ₖ₎ − |Δ|₍ₖ₊₁₎)·sqrt(w₍₁₎ + … + w₍ₖ₎)`, exact for lattice vectors;
/// - otherwise the Σ-norm, each wrapping joint's turns chosen by an exact closest-vector search:
///   a lower bound.
///
/// Joints that wrap are measured the shorter way round, limited joints within their range.
/// Obstacles are ignored, so it is exact only among none. The goal's cells number `K^(N−3)`
/// times at most 54; with more than 4096 settings of the free joints (5 links above 64 angles a
/// turn, 6 links and more at the usual resolutions) the heuristic falls back to the task-space bound `c·|x(q) − x_goal|_W` of the
/// certified heuristic ([`certified_bound_constant`]), which is also consistent, and weak.
#[derive(Clone, Debug)]
pub struct SelfMotionDistance<'a, const N: usize> {
    query: JointQuery<'a, N>,
    /// The goal's cells: configuration and connection length, sorted by the first joint.
    targets: Vec<(Joints<N>, f64)>,
    variances: Option<Joints<N>>,
    turns: Turns<N>,
    /// `F(Δ) ≥ first·|Δ₁|`: the first joint alone bounds the distance from below.
    first: f64,
    bound: Option<f64>,
}

/// The heading scale of the task-space bound, metres per radian (any positive value is valid).
const BOUND_HEADING_SCALE: f64 = 1.0;

/// Most settings of the free joints whose goal cells the heuristic lists.
const MOST_SETTINGS: usize = 4096;

impl<'a, const N: usize> SelfMotionDistance<'a, N> {
    /// The distance to `query`'s goal.
    pub fn new(query: JointQuery<'a, N>) -> Self {
        let (arm, sigma, lattice) = (query.arm(), query.sigma, query.lattice());
        let (targets, bound) = match query.goal_cells(MOST_SETTINGS) {
            Some(cells) => {
                let mut targets: Vec<(Joints<N>, f64)> = cells
                    .into_iter()
                    .map(|(cell, length)| (lattice.joints(cell), length))
                    .collect();
                targets.sort_by(|a, b| a.0[0].total_cmp(&b.0[0]));
                (targets, None)
            }
            None => (
                Vec::new(),
                Some(certified_bound_constant(arm, sigma, BOUND_HEADING_SCALE)),
            ),
        };
        Self {
            query,
            targets,
            variances: sigma.variances().copied(),
            turns: Turns::new(sigma, std::array::from_fn(|j| lattice.wraps(j))),
            first: (1.0 / sigma.inverse()[(0, 0)]).sqrt(),
            bound,
        }
    }

    /// The goal's cells the heuristic measures to (none when it falls back to the task-space
    /// bound).
    pub fn targets(&self) -> usize {
        self.targets.len()
    }

    /// The lattice distance `F(Δ)` of the joint difference `delta` (wrapping joints wrapped).
    fn distance(&self, delta: &Joints<N>) -> f64 {
        let Some(w) = &self.variances else {
            return self.turns.least(delta).0.max(0.0).sqrt();
        };
        let mut order: [(f64, f64); N] = std::array::from_fn(|j| (delta[j].abs(), w[j]));
        order.sort_unstable_by(|a, b| b.0.total_cmp(&a.0));
        let mut weight = 0.0;
        let mut total = 0.0;
        for k in 0..N {
            weight += order[k].1;
            let next = if k + 1 < N { order[k + 1].0 } else { 0.0 };
            total += (order[k].0 - next) * weight.sqrt();
        }
        total
    }

    /// The heuristic at the configuration `q`.
    pub fn from_joints(&self, q: &Joints<N>) -> f64 {
        let q = &crate::kinematics::wrap_joints(q);
        if let Some(c) = self.bound {
            let d = self.query.arm().pose(q).difference(&self.query.goal());
            return c * weighted_length(&d, BOUND_HEADING_SCALE);
        }
        let lattice = self.query.lattice();
        let count = self.targets.len();
        let measure = |(target, connection): &(Joints<N>, f64)| {
            let delta =
                Joints::<N>::from_fn(|joint, _| lattice.difference(joint, q[joint], target[joint]));
            self.distance(&delta) + connection
        };
        // Walk out both ways from the first joint's angle: the first joint's difference alone
        // bounds a target's distance, so each walk stops where that passes the best found.
        let at = self.targets.partition_point(|(t, _)| t[0] < q[0]);
        let mut best = f64::INFINITY;
        let gap = |t: &Joints<N>| {
            let d = t[0] - q[0];
            self.first
                * if lattice.wraps(0) {
                    wrap_angle(d).abs()
                } else {
                    d.abs()
                }
        };
        let (mut up, mut down, mut seen) = (at, at + count, 0);
        let (mut up_open, mut down_open) = (true, true);
        while seen < count && (up_open || down_open) {
            if up_open {
                let target = &self.targets[up % count];
                if gap(&target.0) >= best {
                    up_open = false;
                } else {
                    best = best.min(measure(target));
                    up += 1;
                    seen += 1;
                }
            }
            if down_open && seen < count {
                let target = &self.targets[(down - 1) % count];
                if gap(&target.0) >= best {
                    down_open = false;
                } else {
                    best = best.min(measure(target));
                    down -= 1;
                    seen += 1;
                }
            }
        }
        best
    }
}

impl<const N: usize> Heuristic<JointNode> for SelfMotionDistance<'_, N> {
    fn estimate(&mut self, state: &JointNode) -> f64 {
        match state {
            JointNode::Cell(cell) => self.from_joints(&self.query.lattice().joints(*cell)),
            JointNode::Goal => 0.0,
        }
    }

    fn admissibility(&self) -> Admissibility {
        Admissibility::Consistent
    }
}
