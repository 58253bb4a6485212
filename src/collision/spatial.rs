//! Spatial arms among obstacles: links as capsules, obstacles as boxes, spheres and capsules,
//! the contact tests by `parry3d`.

use nalgebra::{Isometry3, Vector3};
use parry3d_f64::math::{Pose, Rotation, Vector};
use parry3d_f64::query::intersection_test;
use parry3d_f64::shape::{Ball, Capsule, Cuboid, Shape};

use super::{CollisionError, Contact, DEFAULT_RESOLUTION};
use crate::kinematics::Joints;
use crate::kinematics::spatial::{JointKind, SpatialArm};

/// An obstacle in space.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Solid {
    /// A box of `half_extents` along its own axes, placed by `pose`.
    Box {
        /// Its centre and orientation.
        pose: Isometry3<f64>,
        /// Half its size along its x, y and z axes, positive.
        half_extents: [f64; 3],
    },
    /// A ball.
    Sphere {
        /// Its centre.
        centre: [f64; 3],
        /// Its radius, positive.
        radius: f64,
    },
    /// The points within `radius` of the segment `a`–`b`.
    Capsule {
        /// One end of the axis.
        a: [f64; 3],
        /// The other end.
        b: [f64; 3],
        /// Its radius, positive.
        radius: f64,
    },
}

/// An obstacle as `parry3d` tests it.
#[derive(Clone, Debug)]
enum Placed {
    Cuboid(Pose, Cuboid),
    Ball(Pose, Ball),
    Capsule(Capsule),
}

impl Placed {
    fn of(solid: &Solid) -> Self {
        let vector = |p: &[f64; 3]| Vector::new(p[0], p[1], p[2]);
        match solid {
            Solid::Box { pose, half_extents } => {
                let q = pose.rotation.quaternion();
                let t = pose.translation.vector;
                Self::Cuboid(
                    Pose::from_parts(
                        Vector::new(t.x, t.y, t.z),
                        Rotation::from_xyzw(q.i, q.j, q.k, q.w),
                    ),
                    Cuboid::new(vector(half_extents)),
                )
            }
            Solid::Sphere { centre, radius } => {
                Self::Ball(Pose::from_translation(vector(centre)), Ball::new(*radius))
            }
            Solid::Capsule { a, b, radius } => {
                Self::Capsule(Capsule::new(vector(a), vector(b), *radius))
            }
        }
    }

    fn pose_and_shape(&self) -> (Pose, &dyn Shape) {
        match self {
            Self::Cuboid(pose, shape) => (*pose, shape),
            Self::Ball(pose, shape) => (*pose, shape),
            Self::Capsule(shape) => (Pose::IDENTITY, shape),
        }
    }
}

/// Obstacles and a spatial arm's collision model.
///
/// The arm is `N + 1` capsules of one radius: link 0 the base column from the world origin to
/// the first joint, link `k` the segment from joint `k − 1` to joint `k` (where their axes pass,
/// [`SpatialArm::joint_positions`]), link `N` the last joint to the end effector. Links at least
/// three apart in the chain must not touch (the Panda's forearm and hand, or its base column and
/// forearm). Where the links between them are shorter than their two radii, as at the Panda's
/// wrist, their capsules overlap at the joints by construction, so each is trimmed there by the
/// missing length first ([`trimmed_pair`]); [`with_self_collision`](Self::with_self_collision)
/// turns the test off.
///
/// # Checking along a motion
///
/// As in the plane ([`Workspace`](super::Workspace)): a motion moves the joints along the
/// straight joint-space segment between its ends, checked at configurations so spaced that no
/// point of the arm travels more than [`resolution`](Self::resolution) between two of them, with
/// every link thickened by half the resolution. No contact along the motion is missed; clearance
/// below half the resolution counts as contact.
///
/// # Example
///
/// ```
/// use covplan::collision::{Solid, SpatialWorkspace};
/// use covplan::kinematics::Joints;
/// use covplan::kinematics::spatial::models;
///
/// let panda = models::panda();
/// let table = Solid::Box {
///     pose: nalgebra::Isometry3::translation(0.5, 0.0, 0.1),
///     half_extents: [0.2, 0.4, 0.1],
/// };
/// let workspace = SpatialWorkspace::new(vec![table], 0.05)?;
/// let ready = Joints::from(models::PANDA_READY);
/// assert!(workspace.collision(&panda, &ready).is_none());
/// let mut down = ready;
/// down[1] = 1.2; // the shoulder bent forward, the hand into the table
/// assert!(workspace.collision(&panda, &down).is_some());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug)]
pub struct SpatialWorkspace {
    obstacles: Vec<Solid>,
    placed: Vec<Placed>,
    radius: f64,
    self_collision: bool,
    resolution: f64,
}

impl SpatialWorkspace {
    /// Obstacles, with links of `radius` metres.
    ///
    /// # Errors
    ///
    /// [`CollisionError::NonFinite`] or [`CollisionError::NonPositiveSize`] for an obstacle,
    /// [`CollisionError::InvalidThickness`] for a radius that is negative or not finite.
    pub fn new(obstacles: Vec<Solid>, radius: f64) -> Result<Self, CollisionError> {
        if !(radius.is_finite() && radius >= 0.0) {
            return Err(CollisionError::InvalidThickness { value: radius });
        }
        for (obstacle, solid) in obstacles.iter().enumerate() {
            check(obstacle, solid)?;
        }
        Ok(Self {
            placed: obstacles.iter().map(Placed::of).collect(),
            obstacles,
            radius,
            self_collision: true,
            resolution: DEFAULT_RESOLUTION,
        })
    }

    /// The same workspace checking motions at `resolution` metres.
    ///
    /// # Errors
    ///
    /// [`CollisionError::InvalidResolution`] unless finite and positive.
    pub fn with_resolution(mut self, resolution: f64) -> Result<Self, CollisionError> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(CollisionError::InvalidResolution { value: resolution });
        }
        self.resolution = resolution;
        Ok(self)
    }

    /// The same workspace with the self-collision test on or off.
    #[must_use]
    pub fn with_self_collision(mut self, enabled: bool) -> Self {
        self.self_collision = enabled;
        self
    }

    /// The obstacles.
    pub fn obstacles(&self) -> &[Solid] {
        &self.obstacles
    }

    /// The links' radius, metres.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The motion-checking resolution, metres.
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// Whether links that are not neighbours are tested against each other.
    pub fn self_collision(&self) -> bool {
        self.self_collision
    }

    /// The links of the arm at `q` as segments, base column first: `N + 1` of them.
    pub fn links<const N: usize>(arm: &SpatialArm<N>, q: &Joints<N>) -> Vec<Segment> {
        let mut points = vec![Vector3::zeros()];
        points.extend(arm.joint_positions(q));
        points.windows(2).map(|pair| [pair[0], pair[1]]).collect()
    }

    /// What the arm at `q` collides with, if anything: links from the base outwards against
    /// the obstacles in order, then pairs of links.
    pub fn collision<const N: usize>(&self, arm: &SpatialArm<N>, q: &Joints<N>) -> Option<Contact> {
        if !q.iter().all(|value| value.is_finite()) {
            return Some(Contact::NotFinite);
        }
        let links = Self::links(arm, q);
        let margin = self.radius + 0.5 * self.resolution;
        let capsules: Vec<Capsule> = links
            .iter()
            .map(|[a, b]| Capsule::new(vector(a), vector(b), margin))
            .collect();
        for (link, capsule) in capsules.iter().enumerate() {
            for (obstacle, placed) in self.placed.iter().enumerate() {
                let (pose, shape) = placed.pose_and_shape();
                // A query parry cannot answer counts as contact: never taken for free.
                let touches = intersection_test(&Pose::IDENTITY, capsule, &pose, shape)
                    .map_or(true, |hit| hit.intersecting);
                if touches {
                    return Some(Contact::Obstacle { link, obstacle });
                }
            }
        }
        if self.self_collision {
            for first in 0..links.len() {
                for second in first + 3..links.len() {
                    let Some((a, b)) = trimmed_pair(&links, first, second, 2.0 * margin) else {
                        continue;
                    };
                    let (a, b) = (
                        Capsule::new(vector(&a[0]), vector(&a[1]), margin),
                        Capsule::new(vector(&b[0]), vector(&b[1]), margin),
                    );
                    let touches = intersection_test(&Pose::IDENTITY, &a, &Pose::IDENTITY, &b)
                        .map_or(true, |hit| hit.intersecting);
                    if touches {
                        return Some(Contact::SelfCollision { first, second });
                    }
                }
            }
        }
        None
    }

    /// The first contact along the joint-space segment from `from` to `to` (revolute joints the
    /// shorter way round), checked strictly between the ends as the type's docs say, and how
    /// many configurations were checked.
    pub fn motion_collision<const N: usize>(
        &self,
        arm: &SpatialArm<N>,
        from: &Joints<N>,
        to: &Joints<N>,
    ) -> (Option<Contact>, u32) {
        if !from.iter().chain(to.iter()).all(|value| value.is_finite()) {
            return (Some(Contact::NotFinite), 0);
        }
        let from = arm.wrapped(from);
        let step = arm.step(&from, &arm.wrapped(to));
        // Joint j moves every point beyond it by at most |Δq_j| times its distance from the
        // joint's axis (a revolute joint) or by |Δq_j| (a prismatic one); that distance is at
        // most the fixed offsets beyond the joint plus the extension of the prismatic joints
        // beyond it, at either end of the motion.
        let joints = arm.joints();
        let mut beyond = arm.tool().translation.vector.norm();
        let mut travel = 0.0;
        for j in (0..N).rev() {
            if joints[j].kind == JointKind::Revolute {
                travel += step[j].abs() * (beyond + self.radius);
            } else {
                travel += step[j].abs();
                beyond += from[j].abs().max((from[j] + step[j]).abs());
            }
            beyond += joints[j].origin.translation.vector.norm();
        }
        super::first_contact(&from, &step, travel / self.resolution, |q| {
            self.collision(arm, q)
        })
    }
}

impl<const N: usize> super::ArmWorkspace<SpatialArm<N>, N> for SpatialWorkspace {
    fn can_collide(&self) -> bool {
        !self.obstacles.is_empty() || self.self_collision
    }

    fn collision(&self, arm: &SpatialArm<N>, q: &Joints<N>) -> Option<Contact> {
        SpatialWorkspace::collision(self, arm, q)
    }

    fn motion_collision(
        &self,
        arm: &SpatialArm<N>,
        from: &Joints<N>,
        to: &Joints<N>,
    ) -> (Option<Contact>, u32) {
        SpatialWorkspace::motion_collision(self, arm, from, to)
    }
}

/// A link's axis, from its inner joint to its outer one.
pub type Segment = [Vector3<f64>; 2];

/// Links `first < second` as the self-collision test compares them, or `None` when it does not:
/// links fewer than three apart in the chain (neighbours, and links joined by one link, touch at
/// the joints they share whatever their thickness); and when the links between them are shorter
/// than `overlap` (twice the thickened radius), so that their capsules meet at the joints by
/// construction, each is trimmed at its end towards the other by the missing length, a link
/// shorter than its trim not compared at all.
pub fn trimmed_pair(
    links: &[Segment],
    first: usize,
    second: usize,
    overlap: f64,
) -> Option<(Segment, Segment)> {
    if second < first + 3 || second >= links.len() {
        return None;
    }
    let between: f64 = links[first + 1..second]
        .iter()
        .map(|[a, b]| (b - a).norm())
        .sum();
    let trim = overlap - between;
    if trim <= 0.0 {
        return Some((links[first], links[second]));
    }
    let shorten = |[from, to]: Segment| -> Option<Segment> {
        let length = (to - from).norm();
        (length > trim).then(|| [from, from + (to - from) * ((length - trim) / length)])
    };
    let [a, b] = links[first];
    let [c, d] = links[second];
    let kept_first = shorten([a, b])?;
    let [d_kept, c_kept] = shorten([d, c])?;
    Some((kept_first, [c_kept, d_kept]))
}

fn vector(p: &Vector3<f64>) -> Vector {
    Vector::new(p.x, p.y, p.z)
}

fn check(obstacle: usize, solid: &Solid) -> Result<(), CollisionError> {
    let (coordinates, sizes): (Vec<f64>, Vec<f64>) = match solid {
        Solid::Box { pose, half_extents } => (
            pose.translation
                .vector
                .iter()
                .chain(pose.rotation.coords.iter())
                .copied()
                .collect(),
            half_extents.to_vec(),
        ),
        Solid::Sphere { centre, radius } => (centre.to_vec(), vec![*radius]),
        Solid::Capsule { a, b, radius } => (a.iter().chain(b).copied().collect(), vec![*radius]),
    };
    if !coordinates.iter().chain(&sizes).all(|x| x.is_finite()) {
        return Err(CollisionError::NonFinite { obstacle });
    }
    if let Some(&value) = sizes.iter().find(|&&size| size <= 0.0) {
        return Err(CollisionError::NonPositiveSize { obstacle, value });
    }
    Ok(())
}
