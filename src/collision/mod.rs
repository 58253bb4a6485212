//! Obstacles in the plane and the collision tests of an arm among them; for spatial arms,
//! `SpatialWorkspace` (feature `spatial`).
//!
//! A [`Workspace`] holds obstacles (circles, boxes that may be rotated, convex polygons) and the
//! arm's collision model: every link is a capsule, the segment between its joints thickened to
//! [`thickness`](Workspace::thickness), and, optionally, links that are not neighbours must not
//! touch each other. [`ArmNodes::with_workspace`](crate::metric::ArmNodes::with_workspace) makes
//! colliding nodes unusable and colliding edges not traversable.
//!
//! # Checking along an edge
//!
//! An edge moves the joints along the straight joint-space segment between its end
//! configurations (what the arm executes). [`Workspace::motion_collision`] checks configurations
//! along it so spaced that no point of the arm travels more than the workspace's
//! [`resolution`](Workspace::resolution) between two of them, and every check (nodes included)
//! thickens the links by half the resolution more: a point of the arm between two checks is within
//! half a resolution of where one of them put it, so **no collision along the motion is missed**.
//! The price is that clearance below `resolution / 2` counts as contact.
//!
//! # Example
//!
//! ```
//! use covplan::collision::{Obstacle, Workspace};
//! use covplan::kinematics::{Joints, PlanarArm};
//!
//! let arm = PlanarArm::new([1.0, 1.0])?;
//! let wall = Obstacle::Box { center: [1.5, 0.0], size: [0.2, 4.0], angle: 0.0 };
//! let workspace = Workspace::new(vec![wall])?;
//! // Stretched along x the arm crosses the wall; folded back it stays clear of it.
//! assert!(workspace.collision(&arm, &Joints::from([0.0, 0.0])).is_some());
//! assert!(workspace.collision(&arm, &Joints::from([1.5, 1.5])).is_none());
//! // Swinging from one to the other sweeps through the wall.
//! let (hit, _checked) = workspace.motion_collision(&arm, &Joints::from([1.5, 1.5]), &Joints::from([-1.5, -1.5]));
//! assert!(hit.is_some());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#[cfg(feature = "spatial")]
mod spatial;

pub use crate::kinematics::Contact;
use crate::kinematics::{Joints, PlanarArm, wrap_joints};
#[cfg(feature = "spatial")]
pub use spatial::{Segment, Solid, SpatialWorkspace, trimmed_pair};

/// What the node table needs of an arm's obstacles, planar ([`Workspace`]) or spatial
/// (`SpatialWorkspace`): the tests of one configuration and of a joint motion.
pub trait ArmWorkspace<K, const N: usize> {
    /// Whether any configuration can collide (a workspace that cannot is dropped, so it costs
    /// nothing).
    fn can_collide(&self) -> bool;

    /// What the arm at `q` collides with, if anything.
    fn collision(&self, arm: &K, q: &Joints<N>) -> Option<Contact>;

    /// The first contact strictly inside the joint motion `from → to`, and how many
    /// configurations were checked.
    fn motion_collision(&self, arm: &K, from: &Joints<N>, to: &Joints<N>)
    -> (Option<Contact>, u32);
}

impl<const N: usize> ArmWorkspace<PlanarArm<N>, N> for Workspace {
    fn can_collide(&self) -> bool {
        Workspace::can_collide(self)
    }

    fn collision(&self, arm: &PlanarArm<N>, q: &Joints<N>) -> Option<Contact> {
        Workspace::collision(self, arm, q)
    }

    fn motion_collision(
        &self,
        arm: &PlanarArm<N>,
        from: &Joints<N>,
        to: &Joints<N>,
    ) -> (Option<Contact>, u32) {
        Workspace::motion_collision(self, arm, from, to)
    }
}

/// The default [`Workspace::resolution`], metres.
pub const DEFAULT_RESOLUTION: f64 = 0.05;

/// An obstacle in the plane.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Obstacle {
    /// A disc.
    Circle {
        /// Its centre.
        center: [f64; 2],
        /// Its radius, positive.
        radius: f64,
    },
    /// A rectangle of `size` (width along its own x axis, height), centred at `center` and
    /// turned by `angle` radians (0 for an axis-aligned box).
    Box {
        /// Its centre.
        center: [f64; 2],
        /// Width and height, positive.
        size: [f64; 2],
        /// Counter-clockwise rotation, radians.
        angle: f64,
    },
    /// A convex polygon, its vertices in either order (at least 3, no three collinear in a row).
    Polygon {
        /// The vertices.
        vertices: Vec<[f64; 2]>,
    },
}

/// A bad obstacle or collision setting.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CollisionError {
    /// A coordinate, size or angle that is NaN or infinite.
    #[error("obstacle {obstacle} has a coordinate that is not finite")]
    NonFinite {
        /// The obstacle, counted from 0.
        obstacle: usize,
    },
    /// A radius, width or height that is not positive.
    #[error("obstacle {obstacle} has size {value}: radii, widths and heights must be > 0")]
    NonPositiveSize {
        /// The obstacle, counted from 0.
        obstacle: usize,
        /// The size given.
        value: f64,
    },
    /// A polygon that is not convex, has fewer than 3 vertices, or has no area.
    #[error(
        "obstacle {obstacle} is not a convex polygon with at least 3 vertices and positive area \
         ({reason}); split a concave shape into convex ones"
    )]
    NotConvex {
        /// The obstacle, counted from 0.
        obstacle: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// A link thickness that is negative or not finite.
    #[error("link thickness {value}: it must be finite and >= 0")]
    InvalidThickness {
        /// The value given.
        value: f64,
    },
    /// A checking resolution that is not finite and positive.
    #[error("collision resolution {value}: it must be finite and > 0 (metres)")]
    InvalidResolution {
        /// The value given.
        value: f64,
    },
}

/// An obstacle ready for tests: a disc, or a convex polygon counter-clockwise; with its
/// bounding box.
#[derive(Clone, Debug, PartialEq)]
enum Shape {
    Disc { center: [f64; 2], radius: f64 },
    Convex { vertices: Vec<[f64; 2]> },
}

/// Axis-aligned bounds `[min_x, min_y, max_x, max_y]`.
type Bounds = [f64; 4];

/// Obstacles and the arm's collision model.
#[derive(Clone, Debug, PartialEq)]
pub struct Workspace {
    obstacles: Vec<Obstacle>,
    shapes: Vec<(Shape, Bounds)>,
    thickness: f64,
    self_collision: bool,
    resolution: f64,
}

impl Workspace {
    /// An empty workspace: nothing to collide with, not even the arm itself.
    pub fn empty() -> Self {
        Self {
            obstacles: Vec::new(),
            shapes: Vec::new(),
            thickness: 0.0,
            self_collision: false,
            resolution: DEFAULT_RESOLUTION,
        }
    }

    /// A workspace with `obstacles`, links of zero thickness, no self-collision test and the
    /// [`DEFAULT_RESOLUTION`].
    ///
    /// # Errors
    ///
    /// [`CollisionError`] for an obstacle with a non-finite coordinate, a non-positive size, or
    /// a polygon that is not convex.
    pub fn new(obstacles: Vec<Obstacle>) -> Result<Self, CollisionError> {
        let shapes = obstacles
            .iter()
            .enumerate()
            .map(|(index, obstacle)| prepare(index, obstacle))
            .collect::<Result<_, _>>()?;
        Ok(Self {
            obstacles,
            shapes,
            thickness: 0.0,
            self_collision: false,
            resolution: DEFAULT_RESOLUTION,
        })
    }

    /// Gives the links a thickness (metres, the capsule's diameter).
    ///
    /// # Errors
    ///
    /// [`CollisionError::InvalidThickness`] for a negative or non-finite value.
    pub fn with_thickness(mut self, thickness: f64) -> Result<Self, CollisionError> {
        if !(thickness.is_finite() && thickness >= 0.0) {
            return Err(CollisionError::InvalidThickness { value: thickness });
        }
        self.thickness = thickness;
        Ok(self)
    }

    /// Sets the checking resolution along edges (metres; see the [module](self) docs).
    ///
    /// # Errors
    ///
    /// [`CollisionError::InvalidResolution`] for a value that is not finite and positive.
    pub fn with_resolution(mut self, resolution: f64) -> Result<Self, CollisionError> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(CollisionError::InvalidResolution { value: resolution });
        }
        self.resolution = resolution;
        Ok(self)
    }

    /// Also rejects configurations in which two links that are not neighbours touch.
    #[must_use]
    pub fn with_self_collision(mut self, enabled: bool) -> Self {
        self.self_collision = enabled;
        self
    }

    /// The obstacles, as given.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// The links' thickness.
    pub fn thickness(&self) -> f64 {
        self.thickness
    }

    /// Whether links that are not neighbours are tested against each other.
    pub fn self_collision(&self) -> bool {
        self.self_collision
    }

    /// The checking resolution along edges.
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// Whether any configuration can collide: there are obstacles or a self-collision test.
    pub fn can_collide(&self) -> bool {
        !self.obstacles.is_empty() || self.self_collision
    }

    /// The half-width of a link in every check: half the thickness plus half the resolution.
    fn margin(&self) -> f64 {
        0.5 * (self.thickness + self.resolution)
    }

    /// What the arm at `q` collides with, if anything: the first contact found, links from the
    /// base outwards, obstacles in order, then pairs of links.
    pub fn collision<const N: usize>(&self, arm: &PlanarArm<N>, q: &Joints<N>) -> Option<Contact> {
        if !q.iter().all(|angle| angle.is_finite()) {
            return Some(Contact::NotFinite);
        }
        let links = link_segments(arm, q);
        let margin = self.margin();
        for (link, &(inner, outer)) in links.iter().enumerate() {
            let reach = bounds_of(inner, outer, margin);
            for (obstacle, (shape, bounds)) in self.shapes.iter().enumerate() {
                if overlaps(&reach, bounds) && shape_distance(shape, inner, outer) <= margin {
                    return Some(Contact::Obstacle { link, obstacle });
                }
            }
        }
        if self.self_collision {
            for first in 0..N {
                for second in first + 2..N {
                    let ((p, q), (r, s)) = (links[first], links[second]);
                    if segment_distance(p, q, r, s) <= 2.0 * margin {
                        return Some(Contact::SelfCollision { first, second });
                    }
                }
            }
        }
        None
    }

    /// The first contact along the joint-space segment from `from` to `to` (angles wrapped, so
    /// the shorter way round), checked at the configurations strictly between them, spaced as
    /// the [module](self) docs say; and how many configurations were checked. The end
    /// configurations are not checked: they are nodes, checked once each. The number of checks
    /// grows as the inverse of the resolution; a configuration with a non-finite angle is
    /// [`Contact::NotFinite`].
    pub fn motion_collision<const N: usize>(
        &self,
        arm: &PlanarArm<N>,
        from: &Joints<N>,
        to: &Joints<N>,
    ) -> (Option<Contact>, u32) {
        if !from.iter().chain(to.iter()).all(|angle| angle.is_finite()) {
            return (Some(Contact::NotFinite), 0);
        }
        let step = wrap_joints(&(to - from));
        let links = arm.links();
        // Joint i turns everything beyond it: a point of the arm moves at most
        // Σ |Δq_i| · (links i..N) along the segment.
        let mut lever = 0.0;
        let mut travel = 0.0;
        for i in (0..N).rev() {
            lever += links[i];
            travel += step[i].abs() * lever;
        }
        first_contact(from, &step, travel / self.resolution, |q| {
            self.collision(arm, q)
        })
    }

    /// The polygons and discs to draw: per obstacle, its outline (a polygon's vertices, a box's
    /// corners, or a circle's centre and radius).
    #[cfg(feature = "plot")]
    pub(crate) fn outlines(&self) -> impl Iterator<Item = Outline<'_>> {
        self.shapes.iter().map(|(shape, _)| match shape {
            Shape::Disc { center, radius } => Outline::Disc(*center, *radius),
            Shape::Convex { vertices } => Outline::Polygon(vertices),
        })
    }
}

/// The first contact along the joint motion `from + t·step`, `0 < t < 1`, checked at
/// `⌈intervals⌉ − 1` evenly spaced configurations, and how many were checked: what planar and
/// spatial motion checks share once they have bounded the travel.
fn first_contact<const N: usize>(
    from: &Joints<N>,
    step: &Joints<N>,
    intervals: f64,
    mut collision: impl FnMut(&Joints<N>) -> Option<Contact>,
) -> (Option<Contact>, u32) {
    if intervals.is_nan() {
        return (Some(Contact::NotFinite), 0);
    }
    let intervals = intervals.ceil().clamp(1.0, f64::from(u32::MAX)) as u32;
    for k in 1..intervals {
        let q = from + step * (f64::from(k) / f64::from(intervals));
        if let Some(contact) = collision(&q) {
            return (Some(contact), k);
        }
    }
    (None, intervals - 1)
}

/// An obstacle's outline, for drawing.
#[cfg(feature = "plot")]
pub(crate) enum Outline<'a> {
    /// Centre and radius.
    Disc([f64; 2], f64),
    /// Vertices, counter-clockwise.
    Polygon(&'a [[f64; 2]]),
}

/// The links of the arm at `q` as segments from their inner joint to their outer one.
fn link_segments<const N: usize>(arm: &PlanarArm<N>, q: &Joints<N>) -> [([f64; 2], [f64; 2]); N] {
    let (_, sines, cosines) = crate::kinematics::link_directions(q);
    let mut segments = [([0.0; 2], [0.0; 2]); N];
    let (mut x, mut y) = (0.0, 0.0);
    for (k, length) in arm.links().iter().enumerate() {
        let start = [x, y];
        x += length * cosines[k];
        y += length * sines[k];
        segments[k] = (start, [x, y]);
    }
    segments
}

/// Checks `obstacle` and puts it in the form the tests use.
fn prepare(index: usize, obstacle: &Obstacle) -> Result<(Shape, Bounds), CollisionError> {
    let finite = |values: &[f64]| values.iter().all(|v| v.is_finite());
    let non_finite = CollisionError::NonFinite { obstacle: index };
    let positive = |value: f64| {
        if value > 0.0 {
            Ok(())
        } else {
            Err(CollisionError::NonPositiveSize {
                obstacle: index,
                value,
            })
        }
    };
    let shape = match obstacle {
        Obstacle::Circle { center, radius } => {
            if !finite(&[center[0], center[1], *radius]) {
                return Err(non_finite);
            }
            positive(*radius)?;
            Shape::Disc {
                center: *center,
                radius: *radius,
            }
        }
        Obstacle::Box {
            center,
            size,
            angle,
        } => {
            if !finite(&[center[0], center[1], size[0], size[1], *angle]) {
                return Err(non_finite);
            }
            positive(size[0])?;
            positive(size[1])?;
            let (sin, cos) = angle.sin_cos();
            let (hx, hy) = (0.5 * size[0], 0.5 * size[1]);
            let corner =
                |u: f64, v: f64| [center[0] + u * cos - v * sin, center[1] + u * sin + v * cos];
            Shape::Convex {
                vertices: vec![
                    corner(-hx, -hy),
                    corner(hx, -hy),
                    corner(hx, hy),
                    corner(-hx, hy),
                ],
            }
        }
        Obstacle::Polygon { vertices } => {
            if !vertices.iter().all(|v| finite(v)) {
                return Err(non_finite);
            }
            Shape::Convex {
                vertices: counter_clockwise(vertices).map_err(|reason| {
                    CollisionError::NotConvex {
                        obstacle: index,
                        reason,
                    }
                })?,
            }
        }
    };
    let bounds = match &shape {
        Shape::Disc { center, radius } => [
            center[0] - radius,
            center[1] - radius,
            center[0] + radius,
            center[1] + radius,
        ],
        Shape::Convex { vertices } => vertices.iter().fold(
            [
                f64::INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::NEG_INFINITY,
            ],
            |[x0, y0, x1, y1], v| [x0.min(v[0]), y0.min(v[1]), x1.max(v[0]), y1.max(v[1])],
        ),
    };
    Ok((shape, bounds))
}

/// `vertices` counter-clockwise, if they are a strictly convex polygon.
fn counter_clockwise(vertices: &[[f64; 2]]) -> Result<Vec<[f64; 2]>, &'static str> {
    let count = vertices.len();
    if count < 3 {
        return Err("fewer than 3 vertices");
    }
    let at = |index: usize| vertices[index % count];
    let twice_area: f64 = (0..count)
        .map(|index| {
            let (here, next) = (at(index), at(index + 1));
            here[0] * next[1] - next[0] * here[1]
        })
        .sum();
    let scale = vertices
        .iter()
        .flatten()
        .fold(1.0_f64, |largest, coordinate| largest.max(coordinate.abs()));
    if twice_area.abs() <= 1e-12 * scale * scale {
        return Err("no area");
    }
    // Convex: every corner turns the same way, and the turns add up to one full turn (a star
    // turns one way at every corner but winds round more than once).
    let mut winding = 0.0;
    for index in 0..count {
        let (previous, here, next) = (at(index), at(index + 1), at(index + 2));
        let turn = cross(previous, here, next);
        if turn * twice_area <= 0.0 {
            return Err("a vertex turns the other way or is collinear with its neighbours");
        }
        let incoming = [here[0] - previous[0], here[1] - previous[1]];
        let outgoing = [next[0] - here[0], next[1] - here[1]];
        let dot = incoming[0] * outgoing[0] + incoming[1] * outgoing[1];
        winding += (incoming[0] * outgoing[1] - incoming[1] * outgoing[0]).atan2(dot);
    }
    if winding.abs() > 1.5 * std::f64::consts::TAU {
        return Err("it winds round more than once");
    }
    let mut ccw = vertices.to_vec();
    if twice_area < 0.0 {
        ccw.reverse();
    }
    Ok(ccw)
}

/// `(b − a) × (c − a)`: positive when `a, b, c` turn counter-clockwise.
fn cross(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// `bounds_of` the segment `a b` widened by `margin`.
fn bounds_of(a: [f64; 2], b: [f64; 2], margin: f64) -> Bounds {
    [
        a[0].min(b[0]) - margin,
        a[1].min(b[1]) - margin,
        a[0].max(b[0]) + margin,
        a[1].max(b[1]) + margin,
    ]
}

fn overlaps(p: &Bounds, q: &Bounds) -> bool {
    p[0] <= q[2] && q[0] <= p[2] && p[1] <= q[3] && q[1] <= p[3]
}

/// The distance from the segment `a b` to `shape` (0 when they meet).
fn shape_distance(shape: &Shape, a: [f64; 2], b: [f64; 2]) -> f64 {
    match shape {
        Shape::Disc { center, radius } => (point_segment_distance(*center, a, b) - radius).max(0.0),
        Shape::Convex { vertices } => polygon_distance(vertices, a, b),
    }
}

/// The distance from the segment `a b` to the convex polygon `vertices` (counter-clockwise;
/// 0 when the segment meets it, inside included).
pub(crate) fn polygon_distance(vertices: &[[f64; 2]], a: [f64; 2], b: [f64; 2]) -> f64 {
    let n = vertices.len();
    let inside = |p: [f64; 2]| (0..n).all(|i| cross(vertices[i], vertices[(i + 1) % n], p) >= 0.0);
    if inside(a) || inside(b) {
        return 0.0;
    }
    (0..n)
        .map(|i| segment_distance(a, b, vertices[i], vertices[(i + 1) % n]))
        .fold(f64::INFINITY, f64::min)
}

/// The distance from `p` to the segment `a b`.
pub(crate) fn point_segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (ux, uy) = (b[0] - a[0], b[1] - a[1]);
    let (wx, wy) = (p[0] - a[0], p[1] - a[1]);
    let length_squared = ux * ux + uy * uy;
    let t = if length_squared > 0.0 {
        ((wx * ux + wy * uy) / length_squared).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (wx - t * ux).hypot(wy - t * uy)
}

/// The distance between the segments `a b` and `c d` (0 when they meet).
pub(crate) fn segment_distance(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> f64 {
    let (d1, d2) = (cross(c, d, a), cross(c, d, b));
    let (d3, d4) = (cross(a, b, c), cross(a, b, d));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return 0.0;
    }
    // Not crossing properly: the closest pair includes an endpoint (touching gives 0 here).
    point_segment_distance(a, c, d)
        .min(point_segment_distance(b, c, d))
        .min(point_segment_distance(c, a, b))
        .min(point_segment_distance(d, a, b))
}

#[cfg(test)]
#[expect(
    clippy::float_cmp,
    reason = "distances between points of a grid of halves are exact"
)]
mod tests {
    use super::*;

    #[test]
    fn segment_distances_by_hand() {
        // Crossing diagonals of the unit square.
        assert_eq!(
            segment_distance([0.0, 0.0], [1.0, 1.0], [0.0, 1.0], [1.0, 0.0]),
            0.0
        );
        // Parallel, one apart.
        assert_eq!(
            segment_distance([0.0, 0.0], [2.0, 0.0], [0.5, 1.0], [1.5, 1.0]),
            1.0
        );
        // A T that does not touch: the stem ends 0.25 below the bar.
        assert!(
            (segment_distance([-1.0, 0.0], [1.0, 0.0], [0.0, -0.25], [0.0, -2.0]) - 0.25).abs()
                < 1e-15
        );
        // Collinear, apart by 3 along the line.
        assert_eq!(
            segment_distance([0.0, 0.0], [1.0, 0.0], [4.0, 0.0], [5.0, 0.0]),
            3.0
        );
        // Touching at an endpoint.
        assert_eq!(
            segment_distance([0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 5.0]),
            0.0
        );
        // Endpoint to endpoint: a 3-4-5 triangle.
        assert_eq!(
            segment_distance([0.0, 0.0], [-1.0, 0.0], [3.0, 4.0], [3.0, 9.0]),
            5.0
        );
        // A degenerate segment (a point) at distance 2 from a segment's interior.
        assert_eq!(
            point_segment_distance([1.0, 2.0], [0.0, 0.0], [3.0, 0.0]),
            2.0
        );
    }

    #[test]
    fn polygon_distances_by_hand() {
        let square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        // Inside, entirely.
        assert_eq!(polygon_distance(&square, [0.2, 0.2], [0.8, 0.7]), 0.0);
        // Through it, both ends outside.
        assert_eq!(polygon_distance(&square, [-1.0, 0.5], [2.0, 0.5]), 0.0);
        // Beside the right edge, 0.5 away.
        assert_eq!(polygon_distance(&square, [1.5, -1.0], [1.5, 2.0]), 0.5);
        // Off the corner (1, 1) along the diagonal: sqrt(2)·0.5 away.
        let d = polygon_distance(&square, [1.5, 1.5], [3.0, 3.0]);
        assert!((d - 0.5 * 2.0_f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn polygons_are_checked_and_oriented() {
        let clockwise = [[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]];
        let ccw = counter_clockwise(&clockwise).unwrap();
        assert!(cross(ccw[0], ccw[1], ccw[2]) > 0.0);
        // An arrowhead: concave at (0.5, 0.3).
        let concave = [[0.0, 0.0], [0.5, 0.3], [1.0, 0.0], [0.5, 1.0]];
        assert!(counter_clockwise(&concave).is_err());
        // A pentagram turns one way at every vertex but winds twice.
        let star: Vec<[f64; 2]> = (0..5)
            .map(|i| {
                let a = f64::from(i) * 4.0 * std::f64::consts::PI / 5.0;
                [a.cos(), a.sin()]
            })
            .collect();
        assert!(counter_clockwise(&star).is_err());
        assert!(counter_clockwise(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]).is_err());
        assert!(counter_clockwise(&[[0.0, 0.0], [1.0, 0.0]]).is_err());
    }

    #[test]
    fn a_rotated_box_has_the_corners_of_its_rotation() {
        let quarter = std::f64::consts::FRAC_PI_4;
        let diamond = Obstacle::Box {
            center: [0.0, 0.0],
            size: [2.0_f64.sqrt(), 2.0_f64.sqrt()],
            angle: quarter,
        };
        let (Shape::Convex { vertices }, bounds) = prepare(0, &diamond).unwrap() else {
            panic!("a box is a polygon");
        };
        for (got, want) in vertices
            .iter()
            .zip([[0.0, -1.0], [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]])
        {
            assert!((got[0] - want[0]).abs() < 1e-15 && (got[1] - want[1]).abs() < 1e-15);
        }
        for (got, want) in bounds.iter().zip([-1.0, -1.0, 1.0, 1.0]) {
            assert!((got - want).abs() < 1e-15);
        }
        // The segment from (0.9, 0.9) to (2, 2) is 0.9·sqrt2 − sqrt2/2 from the diamond's edge.
        let d = polygon_distance(&vertices, [0.9, 0.9], [2.0, 2.0]);
        assert!((d - (0.9 * 2.0_f64.sqrt() - 0.5 * 2.0_f64.sqrt())).abs() < 1e-12);
    }
}
