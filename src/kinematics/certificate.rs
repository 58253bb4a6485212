//! A certified lower bound on the least motion to a pose: interval arithmetic over boxes of the
//! self-motion set's parameters, and a branch and bound that narrows the boxes until the bound
//! meets the best motion found.
//!
//! The self-motion set of an `N`-link arm is parametrised by its first `N − 3` joints
//! ([`PlanarArm::complete`]): the last three follow in closed form, an elbow bent one way or the
//! other. Over a box of those joints and one bend, every step of the closed form is enclosed in
//! an interval: the free links' heading and end, the wrist's offset from there, the bend
//! (`acos` is monotone, so its interval holds the bend however close the pose is to the edge of
//! reach, once the cosine's interval is widened by its rounding), the direction to the wrist and
//! the shoulder's correction. Each joint's interval then
//! bounds how little it can move, and so the Σ-length from below. Bounds like these shrink with
//! the box, where a Lipschitz bound would not: the closed form's slope is unbounded at the edge
//! of reach.

use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

use super::self_motion::{MOST_BOXES, ROUNDING};
use super::{Covariance, Joints, PlanarArm, Pose, wrap_angle};

/// Each joint's interval is widened by this (radians) before it bounds a motion, to cover the
/// rounding of the angle sums that computed it (the steep steps have margins of their own).
const ROUNDING_MARGIN: f64 = 1e-12;

/// A closed interval of reals; angles are not wrapped, so a width of a whole turn or more says
/// "any angle".
#[derive(Clone, Copy, Debug, PartialEq)]
struct Interval {
    lo: f64,
    hi: f64,
}

impl Interval {
    fn new(lo: f64, hi: f64) -> Self {
        Self { lo, hi }
    }

    fn point(x: f64) -> Self {
        Self { lo: x, hi: x }
    }

    fn width(self) -> f64 {
        self.hi - self.lo
    }

    fn middle(self) -> f64 {
        0.5 * (self.lo + self.hi)
    }

    fn plus(self, other: Self) -> Self {
        Self::new(self.lo + other.lo, self.hi + other.hi)
    }

    fn minus(self, other: Self) -> Self {
        Self::new(self.lo - other.hi, self.hi - other.lo)
    }

    fn times(self, k: f64) -> Self {
        if k >= 0.0 {
            Self::new(k * self.lo, k * self.hi)
        } else {
            Self::new(k * self.hi, k * self.lo)
        }
    }

    fn negated(self) -> Self {
        Self::new(-self.hi, -self.lo)
    }

    fn contains_zero(self) -> bool {
        self.lo <= 0.0 && self.hi >= 0.0
    }

    fn squared(self) -> Self {
        let (a, b) = (self.lo * self.lo, self.hi * self.hi);
        if self.contains_zero() {
            Self::new(0.0, a.max(b))
        } else {
            Self::new(a.min(b), a.max(b))
        }
    }

    /// Whether the interval holds `offset + 2πk` for some integer `k`.
    fn holds_turn_of(self, offset: f64) -> bool {
        let k = ((self.lo - offset) / TAU).ceil();
        offset + TAU * k <= self.hi
    }

    fn cos(self) -> Self {
        if self.width() >= TAU {
            return Self::new(-1.0, 1.0);
        }
        let (a, b) = (self.lo.cos(), self.hi.cos());
        let hi = if self.holds_turn_of(0.0) {
            1.0
        } else {
            a.max(b)
        };
        let lo = if self.holds_turn_of(PI) {
            -1.0
        } else {
            a.min(b)
        };
        Self::new(lo, hi)
    }

    fn sin(self) -> Self {
        self.minus(Self::point(FRAC_PI_2)).cos()
    }

    /// The interval widened by `margin` each side.
    fn widened(self, margin: f64) -> Self {
        Self::new(self.lo - margin, self.hi + margin)
    }

    /// The least circular distance from the angle `x` to an angle of the interval.
    fn circular_distance(self, x: f64) -> f64 {
        if self.width().is_nan() || self.width() >= TAU {
            return 0.0;
        }
        let past = (x - self.lo).rem_euclid(TAU);
        if past <= self.width() {
            0.0
        } else {
            (past - self.width()).min(TAU - past)
        }
    }

    /// The least distance from `x` to a wrapped angle of the interval (its angles wrapped to
    /// (−π, π]) that lies within `[lower, upper]`; `None` if none does.
    fn wrapped_distance_within(self, x: f64, lower: f64, upper: f64) -> Option<f64> {
        let (lower, upper) = (lower.max(-PI), upper.min(PI));
        let distance = |lo: f64, hi: f64| {
            let (lo, hi) = (lo.max(lower), hi.min(upper));
            (lo <= hi).then(|| (lo - x).max(x - hi).max(0.0))
        };
        if self.width().is_nan() || self.width() >= TAU {
            return distance(lower, upper);
        }
        let first = ((-PI - self.hi) / TAU).floor();
        let last = ((PI - self.lo) / TAU).ceil();
        let mut best: Option<f64> = None;
        let mut k = first;
        while k <= last {
            if let Some(found) = distance(self.lo + TAU * k, self.hi + TAU * k) {
                best = Some(best.map_or(found, |b| b.min(found)));
            }
            k += 1.0;
        }
        best
    }
}

/// The angles of the vectors in the box `x × y`, `None` if the box holds the origin (every
/// angle then).
fn angles_of_box(x: Interval, y: Interval) -> Option<Interval> {
    if x.contains_zero() && y.contains_zero() {
        return None;
    }
    // A convex set without the origin subtends less than a half turn: its extreme directions
    // are corners, measured from the centre's direction.
    let reference = y.middle().atan2(x.middle());
    let mut range = Interval::point(reference);
    for (cx, cy) in [(x.lo, y.lo), (x.lo, y.hi), (x.hi, y.lo), (x.hi, y.hi)] {
        let angle = reference + wrap_angle(cy.atan2(cx) - reference);
        range = Interval::new(range.lo.min(angle), range.hi.max(angle));
    }
    Some(range)
}

/// The range of `f` over `bend ⊂ [0, π]`, `f` smooth with its critical points among `critical`.
fn range_of(bend: Interval, critical: Option<f64>, f: impl Fn(f64) -> f64) -> Interval {
    let (a, b) = (f(bend.lo), f(bend.hi));
    let mut range = Interval::new(a.min(b), a.max(b));
    if let Some(c) = critical.filter(|c| *c > bend.lo && *c < bend.hi) {
        let v = f(c);
        range = Interval::new(range.lo.min(v), range.hi.max(v));
    }
    range
}

/// What the bound needs to know of a query: the arm, the goal, the start and how joints move.
pub(super) struct Query<'a, const N: usize> {
    pub(super) arm: &'a PlanarArm<N>,
    pub(super) sigma: &'a Covariance<N>,
    pub(super) start: &'a Joints<N>,
    pub(super) goal: &'a Pose,
    /// Each joint's limits, or `None` for a joint that turns freely.
    pub(super) limits: [Option<(f64, f64)>; N],
}

impl<const N: usize> Query<'_, N> {
    /// A lower bound on the Σ-length from the start to any configuration of the self-motion
    /// set whose free joints lie in `free` and whose bend has the sign `bend_sign`; `+∞` if no
    /// such configuration reaches the goal within the limits.
    fn lower_bound(&self, free: &[Interval], bend_sign: f64) -> f64 {
        let Some(joints) = self.enclose(free, bend_sign) else {
            return f64::INFINITY;
        };
        let mut moves = [0.0; N];
        for (joint, interval) in joints.iter().enumerate() {
            let interval = interval.widened(ROUNDING_MARGIN);
            let from = wrap_angle(self.start[joint]);
            moves[joint] = match self.limits[joint] {
                None => interval.circular_distance(from),
                Some((lower, upper)) => {
                    match interval.wrapped_distance_within(from, lower, upper) {
                        Some(distance) => distance,
                        None => return f64::INFINITY,
                    }
                }
            };
        }
        let squared = match self.sigma.variances() {
            Some(variances) => (0..N).map(|j| variances[j] * moves[j] * moves[j]).sum(),
            // `ΔᵀΣΔ ≥ λ_min ‖Δ‖²`, and each turn of a joint only lengthens `Δ`.
            None => self.sigma.smallest_eigenvalue() * moves.iter().map(|m| m * m).sum::<f64>(),
        };
        squared.max(0.0).sqrt()
    }

    /// Intervals holding every joint of the configurations the lower bound ranges over, `None`
    /// if none reaches the goal.
    fn enclose(&self, free: &[Interval], bend_sign: f64) -> Option<[Interval; N]> {
        let links = self.arm.links();
        let mut joints = [Interval::point(0.0); N];
        let (mut heading, mut base_x, mut base_y) = (
            Interval::point(0.0),
            Interval::point(0.0),
            Interval::point(0.0),
        );
        for (joint, (angle, length)) in free.iter().zip(links).enumerate() {
            joints[joint] = *angle;
            heading = heading.plus(*angle);
            base_x = base_x.plus(heading.cos().times(*length));
            base_y = base_y.plus(heading.sin().times(*length));
        }
        let (a, b, last) = (links[N - 3], links[N - 2], links[N - 1]);
        // Rounding, here and in `complete`, is amplified by what follows: `acos` near ±1 and
        // `atan2` of a wrist near the shoulder. So the wrist's offset is widened by a bound on
        // both computations' rounding of it, and so are the cosine and the correction below.
        let scale = links.iter().sum::<f64>() + self.goal.x.abs() + self.goal.y.abs();
        let position_rounding = 32.0 * f64::EPSILON * scale;
        let (sin, cos) = self.goal.phi.sin_cos();
        let dx = Interval::point(self.goal.x - last * cos)
            .minus(base_x)
            .widened(position_rounding);
        let dy = Interval::point(self.goal.y - last * sin)
            .minus(base_y)
            .widened(position_rounding);
        let squared = dx.squared().plus(dy.squared());
        let cosine_rounding = 8.0 * f64::EPSILON * (squared.hi + (a + b) * (a + b)) / (2.0 * a * b);
        let cosine = squared
            .minus(Interval::point(a * a + b * b))
            .times(1.0 / (2.0 * a * b))
            .widened(cosine_rounding);
        if cosine.lo > 1.0 + ROUNDING || cosine.hi < -1.0 - ROUNDING {
            return None;
        }
        let bend = Interval::new(
            cosine.hi.clamp(-1.0, 1.0).acos(),
            cosine.lo.clamp(-1.0, 1.0).acos(),
        );
        let any = Interval::new(-PI, PI);
        // The shoulder's correction ψ(β) = atan2(b sin β, a + b cos β) and ψ(β) − β, for a bend
        // of [0, π]; the other bend flips both.
        let toward = angles_of_box(dx, dy);
        let (correction, wrist_turn) = match toward {
            Some(_) => {
                let psi = |beta: f64| (b * beta.sin()).atan2(a + b * beta.cos());
                let psi_critical = (b <= a).then(|| (-b / a).acos());
                let turn_critical = (a <= b).then(|| (-a / b).acos());
                // ψ's vector has the wrist's distance as its length: its angle's rounding grows
                // as that distance shrinks.
                let reach = squared.lo.max(0.0).sqrt();
                let psi_rounding = 16.0 * f64::EPSILON * (a + b) * (a + b) / (a.min(b) * reach);
                (
                    range_of(bend, psi_critical, psi).widened(psi_rounding),
                    range_of(bend, turn_critical, |beta| psi(beta) - beta).widened(psi_rounding),
                )
            }
            None => (any, any),
        };
        let (bend, correction, wrist_turn) = if bend_sign >= 0.0 {
            (bend, correction, wrist_turn)
        } else {
            (bend.negated(), correction.negated(), wrist_turn.negated())
        };
        let toward = toward.unwrap_or(Interval::new(-PI, PI + TAU));
        joints[N - 3] = toward.minus(correction).minus(heading);
        joints[N - 2] = bend;
        joints[N - 1] = Interval::point(self.goal.phi)
            .minus(toward)
            .plus(wrist_turn);
        Some(joints)
    }
}

/// A box of free joints, one bend, and its lower bound, ordered by the bound (least first in
/// the heap).
struct Cell {
    bound: f64,
    bend_sign: f64,
    free: Vec<Interval>,
}

impl PartialEq for Cell {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Cell {}

impl PartialOrd for Cell {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Cell {
    fn cmp(&self, other: &Self) -> Ordering {
        other.bound.total_cmp(&self.bound)
    }
}

/// How a certificate ended.
pub(super) struct Certified {
    /// The certified lower bound: no configuration of the self-motion set within the limits is
    /// nearer the start in Σ.
    pub(super) lower: f64,
    /// Boxes split.
    pub(super) boxes: usize,
}

/// Branch and bound over the free joints' `ranges`: boxes whose bound is below
/// `(1 − gap) · best` are split in half along their widest side, their centres measured by
/// `measure` (which returns a shorter length than `best`, if it finds one). Ends when every
/// box's bound is within the gap of the best length, or after [`MOST_BOXES`] splits; `best` is
/// then the best length found.
pub(super) fn certify<const N: usize>(
    query: &Query<'_, N>,
    ranges: &[(f64, f64)],
    best: &mut f64,
    gap: f64,
    mut measure: impl FnMut(&[f64]) -> Option<f64>,
) -> Certified {
    let mut heap = BinaryHeap::new();
    let whole: Vec<Interval> = ranges
        .iter()
        .map(|&(lo, hi)| Interval::new(lo, hi))
        .collect();
    // The least bound of the boxes dropped because it was within `gap` of the best.
    let mut dropped = f64::INFINITY;
    for bend_sign in [1.0, -1.0] {
        let bound = query.lower_bound(&whole, bend_sign);
        if bound.is_finite() {
            heap.push(Cell {
                bound,
                bend_sign,
                free: whole.clone(),
            });
        }
    }
    let mut boxes = 0;
    let mut centre = vec![0.0; ranges.len()];
    while let Some(cell) = heap.peek() {
        if cell.bound >= (1.0 - gap) * *best || boxes == MOST_BOXES {
            break;
        }
        let Some(cell) = heap.pop() else { break };
        boxes += 1;
        for (c, side) in centre.iter_mut().zip(&cell.free) {
            *c = side.middle();
        }
        if let Some(found) = measure(&centre) {
            *best = found.min(*best);
        }
        let widest = (0..cell.free.len())
            .max_by(|&i, &j| cell.free[i].width().total_cmp(&cell.free[j].width()))
            .unwrap_or(0);
        let side = cell.free[widest];
        for half in [
            Interval::new(side.lo, side.middle()),
            Interval::new(side.middle(), side.hi),
        ] {
            let mut free = cell.free.clone();
            free[widest] = half;
            let bound = query.lower_bound(&free, cell.bend_sign);
            if bound < (1.0 - gap) * *best {
                heap.push(Cell {
                    bound,
                    bend_sign: cell.bend_sign,
                    free,
                });
            } else {
                dropped = dropped.min(bound);
            }
        }
    }
    let open = heap.peek().map_or(f64::INFINITY, |cell| cell.bound);
    Certified {
        lower: open.min(dropped).min(*best),
        boxes,
    }
}

#[cfg(test)]
mod tests {
    use rand::rngs::StdRng;
    use rand::{RngExt, SeedableRng};

    use super::*;

    #[test]
    fn interval_cosines_hold_the_cosine_of_every_point() {
        for (lo, hi) in [
            (-0.3, 0.2),
            (2.0, 4.0),
            (-7.0, -6.0),
            (0.5, 7.0),
            (3.0, 3.2),
        ] {
            let range = Interval::new(lo, hi).cos();
            for step in 0..=1000 {
                let x = lo + (hi - lo) * f64::from(step) / 1000.0;
                assert!(range.lo <= x.cos() + 1e-15 && x.cos() <= range.hi + 1e-15);
            }
        }
    }

    #[test]
    fn the_box_angles_hold_every_direction_in_the_box() {
        let (x, y) = (Interval::new(-2.0, -0.5), Interval::new(-0.1, 0.3));
        let range = angles_of_box(x, y).unwrap();
        for i in 0..=20 {
            for j in 0..=20 {
                let px = x.lo + x.width() * f64::from(i) / 20.0;
                let py = y.lo + y.width() * f64::from(j) / 20.0;
                let angle = py.atan2(px);
                let unwrapped = range.middle() + wrap_angle(angle - range.middle());
                assert!(unwrapped >= range.lo - 1e-12 && unwrapped <= range.hi + 1e-12);
            }
        }
        assert!(angles_of_box(Interval::new(-1.0, 1.0), Interval::new(-1.0, 1.0)).is_none());
    }

    /// The bound's soundness: no configuration completed from free joints inside a box is
    /// nearer the start than the box's bound, with and without limits and for both bends.
    #[test]
    fn no_configuration_in_a_box_is_nearer_than_its_bound() {
        use crate::kinematics::JointLimits;
        let mut rng = StdRng::seed_from_u64(12_345_u64);
        let mut uniform = move || rng.random::<f64>();
        let mut measured = 0;
        for instance in 0..300 {
            let links = [
                0.3 + uniform(),
                0.3 + uniform(),
                0.3 + uniform(),
                0.3 + uniform(),
                0.3 + uniform(),
            ];
            let mut arm = PlanarArm::new(links).unwrap();
            let limited = instance % 3 == 0;
            if limited {
                arm = arm.with_limits(JointLimits::symmetric([2.5, 2.8, 2.0, 2.6, 2.2]).unwrap());
            }
            let angle = |u: f64| {
                if limited {
                    -2.0 + 4.0 * u
                } else {
                    -PI + TAU * u
                }
            };
            let variances = std::array::from_fn(|_| 0.2 + uniform());
            let sigma = Covariance::diagonal(variances).unwrap();
            let start = Joints::from(std::array::from_fn(|_| angle(uniform())));
            let goal = arm.pose(&Joints::from(std::array::from_fn(|_| angle(uniform()))));
            let limits = std::array::from_fn(|j| {
                limited.then(|| {
                    (
                        arm.limits().unwrap().lower()[j],
                        arm.limits().unwrap().upper()[j],
                    )
                })
            });
            let query = Query {
                arm: &arm,
                sigma: &sigma,
                start: &start,
                goal: &goal,
                limits,
            };
            for _ in 0..20 {
                let width = 2.0 * uniform().powi(3);
                let free: Vec<Interval> = (0..2)
                    .map(|_| {
                        let lo = angle(uniform()) - width / 2.0;
                        Interval::new(lo, lo + width)
                    })
                    .collect();
                let bounds = [
                    query.lower_bound(&free, 1.0),
                    query.lower_bound(&free, -1.0),
                ];
                for _ in 0..20 {
                    let point = [
                        free[0].lo + free[0].width() * uniform(),
                        free[1].lo + free[1].width() * uniform(),
                    ];
                    let [up, down] = arm.complete(&goal, &point);
                    for (q, bound) in [(up, bounds[0]), (down, bounds[1])] {
                        let Some(q) = q else { continue };
                        let within = arm.limits().is_none_or(|l| l.check(&q).is_ok());
                        if !within {
                            continue;
                        }
                        let mut delta = Joints::<5>::zeros();
                        for j in 0..5 {
                            let d = wrap_angle(q[j]) - wrap_angle(start[j]);
                            delta[j] = if limited { d } else { wrap_angle(d) };
                        }
                        let distance = sigma.norm(&delta);
                        assert!(
                            bound <= distance + 1e-12,
                            "#{instance}: bound {bound} above a configuration at {distance}"
                        );
                        measured += 1;
                    }
                }
            }
        }
        assert!(measured > 50_000, "only {measured} configurations measured");
    }

    /// Near a straight or folded elbow the bend is steep in the wrist's distance, and a wrist
    /// near the shoulder makes the direction steep: the bound must hold there too, on the very
    /// configurations `complete` returns, with the elbow limited (a limited joint whose interval
    /// is lost to rounding would be wrongly ruled out).
    #[test]
    fn the_bound_holds_at_the_edge_of_reach() {
        use crate::kinematics::JointLimits;
        let mut rng = StdRng::seed_from_u64(99_u64);
        let mut uniform = move || rng.random::<f64>();
        let mut measured = 0;
        for instance in 0..4000 {
            let equal = instance % 4 == 0;
            let a = 0.3 + uniform();
            let b = if equal { a } else { 0.3 + uniform() };
            let links = [0.3 + uniform(), a, b, 0.3 + uniform()];
            let limits = JointLimits::symmetric([PI, PI, 3.0, PI]).unwrap();
            let arm = PlanarArm::new(links).unwrap().with_limits(limits);
            // A bend within 1e-9 to 1e-3 of straight or of folded.
            let tiny = 10_f64.powf(-9.0 + 6.0 * uniform());
            let bend = if instance % 2 == 0 { tiny } else { PI - tiny };
            let bend = if bend > 3.0 { tiny } else { bend };
            let q = Joints::from([
                -PI + TAU * uniform(),
                -PI + TAU * uniform(),
                bend,
                uniform(),
            ]);
            let goal = arm.pose(&q);
            let sigma = Covariance::diagonal([1.0, 0.7, 0.4, 0.2]).unwrap();
            let start = Joints::from([0.0, 0.0, 0.0, 0.0]);
            let limits = [None, None, Some((-3.0, 3.0)), None];
            let query = Query {
                arm: &arm,
                sigma: &sigma,
                start: &start,
                goal: &goal,
                limits,
            };
            let free = [Interval::point(q[0])];
            for (found, sign) in arm.complete(&goal, &[q[0]]).into_iter().zip([1.0, -1.0]) {
                let Some(found) = found else { continue };
                if found[2].abs() > 3.0 {
                    continue;
                }
                let mut delta = Joints::<4>::zeros();
                for j in 0..4 {
                    let d = wrap_angle(found[j]) - wrap_angle(start[j]);
                    delta[j] = if j == 2 { d } else { wrap_angle(d) };
                }
                let bound = query.lower_bound(&free, sign);
                let distance = sigma.norm(&delta);
                assert!(
                    bound <= distance + 1e-12,
                    "#{instance}: bound {bound} above {distance} (bend {})",
                    found[2]
                );
                measured += 1;
            }
        }
        assert!(measured > 3000, "only {measured} measured");
    }

    #[test]
    fn wrapped_distances_respect_wrapping_and_limits() {
        let interval = Interval::new(3.0, 3.5);
        assert!(interval.circular_distance(3.2).abs() < 1e-15);
        assert!((interval.circular_distance(-3.0) - 0.0).abs() < 1e-12);
        // The shorter way from 0 is down, past −π.
        assert!((interval.circular_distance(0.0) - (TAU - 3.5)).abs() < 1e-12);
        // Wrapped, the interval is [3, π] and [−π, 3.5 − 2π]; limits keep only the first.
        let within = interval.wrapped_distance_within(0.0, -1.0, PI).unwrap();
        assert!((within - 3.0).abs() < 1e-12);
        assert!(interval.wrapped_distance_within(0.0, -1.0, 2.0).is_none());
    }
}
