//! The self-motion set of a pose (every configuration whose end effector is there) and the least
//! Σ-length of a joint motion into it: the yardstick a planner's executed motion is measured
//! against.

use std::f64::consts::{PI, TAU};

use super::certificate::{self, Query};
use super::{Covariance, Joints, KinematicsError, PlanarArm, Pose, sin_cos, wrap_angle};

/// The least Σ-length of a joint motion from a configuration to a pose, found by
/// [`PlanarArm::least_motion`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct LeastMotion<const N: usize> {
    /// The Σ-length `sqrt(ΔqᵀΣΔq)` of the straight joint motion `Δq = end − start`.
    pub length: f64,
    /// A certified lower bound on the least length: no joint motion to the goal within the
    /// limits is shorter (up to rounding, about 1e-12 rad a joint). It equals `length` for 3
    /// links; for more it is within the gap asked for (a fraction of `length`,
    /// [`DEFAULT_GAP`] by default) unless the search stopped at its budget of
    /// [`MOST_BOXES`] boxes first.
    pub lower: f64,
    /// Where the motion ends: `start + Δq`, not wrapped, so a joint may end more than half a turn
    /// from where it began only if turning that way is shorter in Σ.
    pub end: Joints<N>,
    /// Configurations of the self-motion set measured on the way.
    pub configurations: usize,
    /// Boxes of the self-motion set's parameters the certificate split (0 for 3 links).
    pub boxes: usize,
}

/// The fraction of the length that [`PlanarArm::least_motion`] certifies the bound to.
pub const DEFAULT_GAP: f64 = 1e-6;

/// The most boxes the certificate splits before it settles for the gap reached.
pub const MOST_BOXES: usize = 1 << 16;

/// Samples per free joint of the coarse pass, by the number of free joints (`N − 3`), for about
/// 2¹² to 2¹⁷ configurations in all; each is then refined.
const COARSE: [usize; 6] = [1, 4096, 360, 48, 18, 10];

/// The coarse pass's best distinct samples that are refined: a coarse grid can rank two basins
/// wrongly, so more than one is followed.
const REFINED: usize = 8;

/// The closest-vector search tries turns within this many of each joint's best real-valued
/// choice. Its radius is at most `sqrt(κN)/2` for the condition number `κ` of `Σ`, so this
/// bounds nothing unless `κN > 1024`, and keeps a nearly singular `Σ` from enumerating without
/// end.
const MOST_TURNS: f64 = 16.0;

/// Rounding can put a reachable straight or folded elbow a hair beyond it (in the cosine).
pub(super) const ROUNDING: f64 = 1e-12;

/// The refinement halves its step after this many moves at one step.
const MOST_MOVES: usize = 64;

/// The refinement stops when its step is this small (radians).
const NARROWEST: f64 = 1e-13;

impl<const N: usize> PlanarArm<N> {
    /// The configurations whose end effector is at `pose` and whose first `N − 3` joints are
    /// `free`: the last three links in closed form, with the second-to-last joint bent one way
    /// and the other.
    ///
    /// # Returns
    ///
    /// Two configurations, joints wrapped to (−π, π], or `None` in their place where the last
    /// three links cannot reach (both `None` also when `free` does not hold `N − 3` angles).
    /// Where that joint is straight or folded the two are one, returned once. Joint limits are
    /// not applied.
    ///
    /// # Complexity
    ///
    /// `O(N)`, no allocation.
    ///
    /// # Example
    ///
    /// ```
    /// use covplan::kinematics::{Joints, PlanarArm};
    ///
    /// let arm = PlanarArm::new([1.0, 0.8, 0.6, 0.4])?;
    /// let pose = arm.pose(&Joints::from([0.3, -0.4, 0.9, 0.2]));
    /// let [up, down] = arm.complete(&pose, &[0.3]);
    /// for q in [up.unwrap(), down.unwrap()] {
    ///     let reached = arm.pose(&q);
    ///     assert!((reached.x - pose.x).abs() < 1e-12 && (reached.y - pose.y).abs() < 1e-12);
    /// }
    /// # Ok::<(), covplan::kinematics::KinematicsError>(())
    /// ```
    pub fn complete(&self, pose: &Pose, free: &[f64]) -> [Option<Joints<N>>; 2] {
        if N < 3 || free.len() != N - 3 {
            return [None, None];
        }
        let links = self.links();
        // Where the free links end (the base of link N − 3) and their heading.
        let (mut heading, mut base_x, mut base_y) = (0.0, 0.0, 0.0);
        for (angle, length) in free.iter().zip(links) {
            heading += angle;
            let (sin, cos) = sin_cos(heading);
            base_x += length * cos;
            base_y += length * sin;
        }
        let (a, b, last) = (links[N - 3], links[N - 2], links[N - 1]);
        // From there to the wrist (the start of the last link).
        let (sin, cos) = sin_cos(pose.phi);
        let (dx, dy) = (pose.x - last * cos - base_x, pose.y - last * sin - base_y);
        // The bend's cosine, and its sine from the factors 1 ∓ cos computed from the distance
        // itself: acos near ±1 would lose half the digits.
        let squared = dx * dx + dy * dy;
        let cosine = (squared - a * a - b * b) / (2.0 * a * b);
        let below_one = ((a + b) * (a + b) - squared) / (2.0 * a * b);
        let above_minus_one = (squared - (a - b) * (a - b)) / (2.0 * a * b);
        if !(below_one >= -ROUNDING && above_minus_one >= -ROUNDING) {
            return [None, None];
        }
        let sine = (below_one.max(0.0) * above_minus_one.max(0.0)).sqrt();
        let bend = sine.atan2(cosine);
        let toward = dy.atan2(dx);
        // `sine` is the bend's sine: the bend's sign, the other way, flips it.
        let solve = |bend: f64, sine: f64| {
            let first = toward - (b * sine).atan2(a + b * cosine) - heading;
            let mut joints = Joints::<N>::zeros();
            for (joint, angle) in free.iter().enumerate() {
                joints[joint] = wrap_angle(*angle);
            }
            joints[N - 3] = wrap_angle(first);
            joints[N - 2] = wrap_angle(bend);
            joints[N - 1] = wrap_angle(pose.phi - heading - first - bend);
            joints
        };
        let one = solve(bend, sine);
        let other = (bend > 0.0 && bend < PI).then(|| solve(-bend, -sine));
        [Some(one), other]
    }

    /// The least Σ-length of any joint motion from `start` to a configuration whose end
    /// effector is at `goal`, with no obstacles: the bound no planner's executed motion can beat,
    /// certified to within [`DEFAULT_GAP`] of its length ([`least_motion_within`]).
    ///
    /// [`least_motion_within`]: Self::least_motion_within
    ///
    /// # Errors
    ///
    /// As [`least_motion_within`].
    ///
    /// # Example
    ///
    /// ```
    /// use covplan::kinematics::{Covariance, Joints, PlanarArm, Pose};
    ///
    /// let arm = PlanarArm::new([1.0, 1.0, 1.0])?;
    /// let sigma = Covariance::diagonal([1.0, 1.0, 1.0]).unwrap();
    /// let start = Joints::from([0.0, 0.0, 0.0]);
    /// // Straight up: the same shape turned a quarter turn at the base.
    /// let least = arm.least_motion(&sigma, &start, &Pose::new(0.0, 3.0, std::f64::consts::FRAC_PI_2))?;
    /// assert!((least.length - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
    /// assert_eq!(least.lower, least.length);
    /// # Ok::<(), covplan::kinematics::KinematicsError>(())
    /// ```
    pub fn least_motion(
        &self,
        sigma: &Covariance<N>,
        start: &Joints<N>,
        goal: &Pose,
    ) -> Result<LeastMotion<N>, KinematicsError> {
        self.least_motion_within(sigma, start, goal, DEFAULT_GAP)
    }

    /// The least Σ-length of any joint motion from `start` to a configuration whose end
    /// effector is at `goal`, with no obstacles, and a certified lower bound on it within `gap`.
    ///
    /// Joints without limits may turn either way round; a joint with limits moves within them
    /// (its range is an interval, so the straight motion between two allowed angles is allowed).
    /// The motion is then a straight line in joint space, and the least length is the least
    /// Σ-distance from `start` to the goal's self-motion set, each joint's turns chosen by an
    /// exact closest-vector search in the Σ-norm (exact while the condition number of `Σ` times
    /// `N` is at most 1024; beyond, turns are tried within 16 of their real-valued best).
    ///
    /// For 3 links the self-motion set is at most two configurations and the result is exact.
    /// For `N > 3` it is a manifold of `N − 3` dimensions, parametrised by the first `N − 3`
    /// joints ([`complete`](Self::complete)):
    ///
    /// 1. a grid over those joints finds the basins (2π/4096 apart for 4 links, 2¹² to 2¹⁷
    ///    configurations for more), and the best of them are narrowed to 1e-13 rad by a compass
    ///    search;
    /// 2. a branch and bound then certifies the result: over a box of free joints and one elbow
    ///    bend, interval arithmetic through the closed form bounds each joint's least move, and
    ///    so the length, from below (for a correlated `Σ` through its smallest eigenvalue, which
    ///    is looser). Boxes whose bound is below the best length less the gap are halved, their
    ///    centres measured (and narrowed, if better) until every box is within the gap. A basin
    ///    the grid missed is found this way too.
    ///
    /// The method is in `docs/background.md` ("The least motion").
    ///
    /// # Arguments
    ///
    /// * `sigma`: the joint covariance `Σ` that weighs the motion.
    /// * `start`: where the arm is; it must be within the limits.
    /// * `goal`: the pose to reach.
    /// * `gap`: how close, as a fraction of the length, the certified lower bound must come:
    ///   `1e-6` proves the length within a millionth; `0` spends the whole budget;
    ///   `f64::INFINITY` skips the certificate (`lower` is then 0).
    ///
    /// # Returns
    ///
    /// The least length found (attained: `end` reaches the goal), the certified lower bound
    /// `lower ≤ length`, the configuration that attains the length and the configurations
    /// measured. `lower ≥ (1 − gap) · length` unless the branch and bound reached
    /// [`MOST_BOXES`] boxes first, which `lower` then shows.
    ///
    /// # Errors
    ///
    /// [`KinematicsError::TooFewLinksToPlan`] for fewer than 3 links,
    /// [`KinematicsError::NonFiniteJoints`] or [`KinematicsError::NonFinitePose`] for NaN or
    /// infinite inputs, [`KinematicsError::InvalidGap`] for a negative or NaN gap,
    /// [`KinematicsError::Unusable`] for a start outside the limits or a goal out of reach,
    /// [`KinematicsError::NoConfigurationWithinLimits`] for a goal that only configurations
    /// outside the limits reach: proved so by the branch and bound, unless its budget ran out
    /// first or the gap is infinite (then no configuration was found, which is not a proof).
    ///
    /// # Complexity
    ///
    /// `O(1)` for 3 links. For more, about 2¹⁷ configurations for the grid, then the branch
    /// and bound: at most [`MOST_BOXES`] boxes. At the default gap 4 links take a few thousand
    /// (a few milliseconds); for 5 and 6 links the budget usually ends the search first, near
    /// gaps of 1e-4 and 1e-1 (`docs/results/joint-space.md#the-bounds-certificate`).
    ///
    /// # Example
    ///
    /// ```
    /// use covplan::kinematics::{Covariance, Joints, PlanarArm, Pose};
    ///
    /// let arm = PlanarArm::new([1.0, 0.8, 0.6, 0.4])?;
    /// let sigma = Covariance::diagonal([1.0, 0.5, 0.25, 0.1]).unwrap();
    /// let start = Joints::from([0.0, 0.0, 0.0, 0.0]);
    /// let least = arm.least_motion_within(&sigma, &start, &Pose::new(0.5, 1.5, 2.0), 1e-6)?;
    /// // Proved: no motion to the pose is shorter than a millionth below the one found.
    /// assert!(least.lower <= least.length && least.lower >= (1.0 - 1e-6) * least.length);
    /// # Ok::<(), covplan::kinematics::KinematicsError>(())
    /// ```
    pub fn least_motion_within(
        &self,
        sigma: &Covariance<N>,
        start: &Joints<N>,
        goal: &Pose,
        gap: f64,
    ) -> Result<LeastMotion<N>, KinematicsError> {
        if N < 3 {
            return Err(KinematicsError::TooFewLinksToPlan { links: N });
        }
        if let Some((joint, &value)) = start.iter().enumerate().find(|(_, q)| !q.is_finite()) {
            return Err(KinematicsError::NonFiniteJoints { joint, value });
        }
        if !goal.is_finite() {
            return Err(KinematicsError::NonFinitePose { pose: *goal });
        }
        if gap.is_nan() || gap < 0.0 {
            return Err(KinematicsError::InvalidGap { gap });
        }
        self.reachability(goal)
            .map_err(|reason| KinematicsError::Unusable {
                pose: *goal,
                reason,
            })?;
        if let Some(limits) = self.limits() {
            limits
                .check(start)
                .map_err(|reason| KinematicsError::Unusable {
                    pose: self.pose(start),
                    reason,
                })?;
        }
        let measure = Measure::new(self, sigma, start);
        let mut search = Search {
            arm: self,
            goal,
            measure: &measure,
            configurations: 0,
        };
        let mut best = search.least();
        let found = best.map_or(f64::INFINITY, |(length, _)| length);
        let (lower, boxes) = if N == 3 {
            (found, 0)
        } else if gap.is_infinite() {
            (0.0, 0)
        } else {
            let limits = std::array::from_fn(|joint| match self.limits() {
                Some(limits) if !measure.turns.turning[joint] => {
                    Some((limits.lower()[joint], limits.upper()[joint]))
                }
                _ => None,
            });
            let query = Query {
                arm: self,
                sigma,
                start,
                goal,
                limits,
            };
            let ranges = search.ranges();
            let spacing = Search::<N>::spacing(&ranges);
            let mut length = found;
            let certified = certificate::certify(&query, &ranges, &mut length, gap, |centre| {
                let shorter = search.at(centre)?;
                if best.is_some_and(|(length, _)| shorter.0 >= length) {
                    return None;
                }
                let refined = search.refine(centre, &spacing, &ranges).unwrap_or(shorter);
                best = Some(refined);
                Some(refined.0)
            });
            (certified.lower, certified.boxes)
        };
        match best {
            Some((length, end)) => Ok(LeastMotion {
                length,
                lower: lower.min(length),
                end,
                configurations: search.configurations,
                boxes,
            }),
            None => Err(KinematicsError::NoConfigurationWithinLimits { pose: *goal }),
        }
    }
}

/// The search over the self-motion set's parameters (the first `N − 3` joints).
struct Search<'a, const N: usize> {
    arm: &'a PlanarArm<N>,
    goal: &'a Pose,
    measure: &'a Measure<N>,
    configurations: usize,
}

impl<const N: usize> Search<'_, N> {
    /// The least length over the self-motion set and its end, `None` if no configuration within
    /// the limits reaches the goal.
    fn least(&mut self) -> Option<(f64, Joints<N>)> {
        let dims = N - 3;
        if dims == 0 {
            return self.at(&[]);
        }
        let ranges = self.ranges();
        let samples = Self::samples();
        // The feasible samples' lengths and where their free joints start in `points`.
        let mut coarse: Vec<(f64, usize)> = Vec::new();
        let mut points: Vec<f64> = Vec::new();
        let mut free = vec![0.0; dims];
        let mut index = vec![0_usize; dims];
        'grid: loop {
            for joint in 0..dims {
                let (lower, upper) = ranges[joint];
                free[joint] = lower + (upper - lower) * index[joint] as f64 / samples as f64;
            }
            if let Some((length, _)) = self.at(&free) {
                coarse.push((length, points.len()));
                points.extend_from_slice(&free);
            }
            for count in &mut index {
                *count += 1;
                if *count < samples {
                    continue 'grid;
                }
                *count = 0;
            }
            break;
        }
        coarse.sort_by(|a, b| a.0.total_cmp(&b.0));
        let spacing = Self::spacing(&ranges);
        let mut followed: Vec<&[f64]> = Vec::new();
        let mut best: Option<(f64, Joints<N>)> = None;
        for &(_, at) in &coarse {
            if followed.len() == REFINED {
                break;
            }
            let free = &points[at..at + dims];
            // Samples next to one already followed lie in its basin.
            let near = |other: &&[f64]| {
                (0..dims).all(|j| wrap_angle(other[j] - free[j]).abs() <= 1.5 * spacing[j])
            };
            if followed.iter().any(near) {
                continue;
            }
            followed.push(free);
            if let Some(refined) = self.refine(free, &spacing, &ranges)
                && best.is_none_or(|(length, _)| refined.0 < length)
            {
                best = Some(refined);
            }
        }
        best
    }

    /// Samples per free joint of the coarse grid.
    fn samples() -> usize {
        COARSE[(N - 3).min(COARSE.len() - 1)]
    }

    /// The ranges the free joints sweep.
    fn ranges(&self) -> Vec<(f64, f64)> {
        (0..N - 3).map(|joint| self.range(joint)).collect()
    }

    /// The coarse grid's spacing on each free joint.
    fn spacing(ranges: &[(f64, f64)]) -> Vec<f64> {
        ranges
            .iter()
            .map(|(lower, upper)| (upper - lower) / Self::samples() as f64)
            .collect()
    }

    /// The range the free joint `joint` sweeps: its limits, or a whole turn.
    fn range(&self, joint: usize) -> (f64, f64) {
        match self.arm.limits() {
            Some(limits) if !self.measure.turns.turning[joint] => {
                (limits.lower()[joint], limits.upper()[joint])
            }
            _ => (-PI, PI),
        }
    }

    /// Narrows a basin around `free` by a compass search: a step up or down each free joint
    /// while that shortens the motion, the step halved when neither does (or after
    /// [`MOST_MOVES`] moves, which a narrow diagonal valley would otherwise take at a tiny
    /// step), down to [`NARROWEST`].
    fn refine(
        &mut self,
        free: &[f64],
        spacing: &[f64],
        ranges: &[(f64, f64)],
    ) -> Option<(f64, Joints<N>)> {
        let mut centre = free.to_vec();
        let mut best = self.at(&centre)?;
        let mut step = spacing.iter().copied().fold(0.0, f64::max);
        let mut candidate = centre.clone();
        let mut moves = 0;
        while step > NARROWEST {
            let mut moved = false;
            for joint in 0..centre.len() {
                for direction in [1.0, -1.0] {
                    candidate.copy_from_slice(&centre);
                    let value = centre[joint] + direction * step;
                    let (lower, upper) = ranges[joint];
                    candidate[joint] = if self.measure.turns.turning[joint] {
                        value
                    } else {
                        value.clamp(lower, upper)
                    };
                    if let Some(found) = self.at(&candidate)
                        && found.0 < best.0
                    {
                        best = found;
                        centre.copy_from_slice(&candidate);
                        moved = true;
                        break;
                    }
                }
            }
            moves += usize::from(moved);
            if !moved || moves == MOST_MOVES {
                step /= 2.0;
                moves = 0;
            }
        }
        Some(best)
    }

    /// The least length to the configurations with these free joints, if any is allowed.
    fn at(&mut self, free: &[f64]) -> Option<(f64, Joints<N>)> {
        let mut best: Option<(f64, Joints<N>)> = None;
        for q in self.arm.complete(self.goal, free).into_iter().flatten() {
            self.configurations += 1;
            if let Some(found) = self.measure.to(&q)
                && best.is_none_or(|(length, _)| found.0 < length)
            {
                best = Some(found);
            }
        }
        best
    }
}

/// Σ-distances from one start, with each joint's turns chosen best.
struct Measure<const N: usize> {
    start: Joints<N>,
    limits: Option<([f64; N], [f64; N])>,
    turns: Turns<N>,
}

impl<const N: usize> Measure<N> {
    fn new(arm: &PlanarArm<N>, sigma: &Covariance<N>, start: &Joints<N>) -> Self {
        let mut turns = [true; N];
        let limits = arm
            .limits()
            .map(|limits| (*limits.lower(), *limits.upper()));
        if let Some((lower, upper)) = &limits {
            for joint in 0..N {
                turns[joint] = lower[joint] <= -PI && upper[joint] >= PI;
            }
        }
        Self {
            start: *start,
            limits,
            turns: Turns::new(sigma, turns),
        }
    }

    /// The least Σ-length from the start to `q` (joints wrapped) and where that motion ends;
    /// `None` if `q` is outside the limits.
    fn to(&self, q: &Joints<N>) -> Option<(f64, Joints<N>)> {
        let mut delta = Joints::<N>::zeros();
        for joint in 0..N {
            let (from, to) = (wrap_angle(self.start[joint]), wrap_angle(q[joint]));
            if let Some((lower, upper)) = &self.limits
                && !self.turns.turning[joint]
                && !(to >= lower[joint] && to <= upper[joint])
            {
                return None;
            }
            delta[joint] = if self.turns.turning[joint] {
                wrap_angle(to - from)
            } else {
                to - from
            };
        }
        let (squared, step) = self.turns.least(&delta);
        Some((squared.max(0.0).sqrt(), self.start + step))
    }
}

/// The least Σ-norm of a joint difference over the whole turns its turning joints may add.
#[derive(Clone, Debug)]
pub(crate) struct Turns<const N: usize> {
    sigma: Covariance<N>,
    /// Whether a joint may turn past ±π (it has no limits, or limits of a whole turn).
    turning: [bool; N],
    /// `Lᵀ` of `Σ = L Lᵀ`: `‖Lᵀ Δ‖² = ΔᵀΣΔ`, upper triangular.
    upper: nalgebra::SMatrix<f64, N, N>,
}

impl<const N: usize> Turns<N> {
    /// The search for `sigma`, the joints marked in `turns` free to turn.
    pub(crate) fn new(sigma: &Covariance<N>, turns: [bool; N]) -> Self {
        Self {
            sigma: *sigma,
            turning: turns,
            upper: sigma.cholesky().transpose(),
        }
    }

    /// `min_k ‖Δ + 2πk‖²_Σ` over integer `k` (zero for joints that do not turn), and the
    /// difference that attains it. `delta`'s turning joints should be wrapped already: the
    /// search starts from there.
    pub(crate) fn least(&self, delta: &Joints<N>) -> (f64, Joints<N>) {
        let mut best = (self.sigma.norm_squared(delta), *delta);
        if self.sigma.is_diagonal() {
            // Each joint's turns are then independent, and wrapping chose them.
            return best;
        }
        let mut x = *delta;
        self.closest(N, 0.0, delta, &mut x, &mut best);
        best
    }

    /// Fincke–Pohst enumeration of the turns `k` (of the joints that turn) minimising
    /// `‖Lᵀ(Δ + 2πk)‖²`, coordinates fixed from the last down: `level` is the number still free,
    /// `partial` the sum of the fixed rows' squares.
    fn closest(
        &self,
        level: usize,
        partial: f64,
        delta: &Joints<N>,
        x: &mut Joints<N>,
        best: &mut (f64, Joints<N>),
    ) {
        if level == 0 {
            if partial < best.0 {
                *best = (partial, *x);
            }
            return;
        }
        let i = level - 1;
        let diagonal = self.upper[(i, i)];
        let rest: f64 = (i + 1..N).map(|j| self.upper[(i, j)] * x[j]).sum();
        let room = best.0 - partial;
        if room < 0.0 {
            return;
        }
        let (low, high) = if self.turning[i] {
            let centre = -(rest / diagonal + delta[i]) / TAU;
            let radius = (room.sqrt() / (TAU * diagonal)).min(MOST_TURNS);
            ((centre - radius).ceil(), (centre + radius).floor())
        } else {
            (0.0, 0.0)
        };
        let mut k = low;
        while k <= high {
            x[i] = delta[i] + TAU * k;
            let row = diagonal * x[i] + rest;
            self.closest(level - 1, partial + row * row, delta, x, best);
            k += 1.0;
        }
        x[i] = delta[i];
    }
}
