//! The paper's experiment: its arms, queries and planners, and the comparison of their paths.
//!
//! *Kinematic Path Planning Under Uncertainty* plans two 4-link arms with Covariant A\* and with
//! Euclidean A\* between two poses. [`Scenario`] holds one arm and query ([`Scenario::arm1`],
//! [`Scenario::arm2`], and [`Scenario::three_link`], where an exact oracle exists), and
//! [`compare`] plans it with the task-space [`Planner`]s, measures every path on one scale
//! ([`PathMeasures`]), and plans it in joint space too ([`joint_space_settings`]), against the
//! least motion. The `paper` example prints and draws what this computes.

use std::f64::consts::{FRAC_PI_2, PI};

use crate::collision::Workspace;
use crate::kinematics::{
    Covariance, CovarianceError, IkSettings, JointLimits, Joints, KinematicsError, PlanarArm, Pose,
    Unusable, wrap_joints,
};
use crate::lattice::{Se2Error, Se2Lattice};
use crate::metric::{ArmMetric, ArmNodes, CostRule, EdgeCost, IkPolicy, MetricError};
use crate::planner::{
    Algorithm, ArmPlan, HeuristicKind, JointPlan, MetricKind, PathMeasures, PlanError,
    PlannerSettings, PolicyKind, Space, plan_counted, plan_joint_space,
};

/// One of the planners the paper compares (and its replica), or one of ours beside them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Planner {
    /// Covariant A\* as it should be run: canonical IK, the covariant cost `M` under the trapezoid
    /// rule, the certified (consistent) heuristic. Optimal on the lattice.
    Covariant,
    /// The paper's planner as described: IK seeded from the parent, the left-point rule of its
    /// eq. 11, its straight-line covariant heuristic (inadmissible).
    Replica,
    /// Euclidean A\*: task-space length with heading scale 1 m/rad, canonical IK for node
    /// validity, the exact straight-line heuristic.
    Euclidean,
    /// Euclidean A\* with the paper's IK: each node's configuration seeded from its parent's,
    /// so the arm follows the route continuously instead of one posture per cell.
    EuclideanSeeded,
    /// Covariant A\* weighted: the same search with `f = g + εh` at
    /// [`WEIGHT`](Self::WEIGHT), whose path costs at most ε times the optimum.
    CovariantWeighted,
}

impl Planner {
    /// All five task-space planners: the paper's three in the order of its figures, then the
    /// seeded Euclidean baseline and weighted Covariant A\*.
    pub const ALL: [Self; 5] = [
        Self::Covariant,
        Self::Replica,
        Self::Euclidean,
        Self::EuclideanSeeded,
        Self::CovariantWeighted,
    ];

    /// The weight ε of [`CovariantWeighted`](Self::CovariantWeighted).
    pub const WEIGHT: f64 = 2.0;

    /// The name printed in tables and legends.
    pub const fn label(self) -> &'static str {
        match self {
            Self::Covariant => "Covariant A*",
            Self::Replica => "paper replica",
            Self::Euclidean => "Euclidean A*",
            Self::EuclideanSeeded => "Euclidean A* (seeded IK)",
            Self::CovariantWeighted => "Covariant A* (ε = 2)",
        }
    }

    /// Its settings: A\* with the metric, rule, IK policy, heuristic and weight the planner
    /// names.
    pub fn settings(self) -> PlannerSettings {
        let (metric, rule, ik, heuristic) = match self {
            Self::Covariant | Self::CovariantWeighted => (
                MetricKind::Covariant,
                CostRule::Trapezoid,
                PolicyKind::Canonical,
                HeuristicKind::CertifiedBound,
            ),
            Self::Replica => (
                MetricKind::Covariant,
                CostRule::LeftPoint,
                PolicyKind::Seeded,
                HeuristicKind::StraightLine,
            ),
            Self::Euclidean => (
                MetricKind::Euclidean,
                CostRule::Trapezoid,
                PolicyKind::Canonical,
                HeuristicKind::CertifiedBound,
            ),
            Self::EuclideanSeeded => (
                MetricKind::Euclidean,
                CostRule::Trapezoid,
                PolicyKind::Seeded,
                HeuristicKind::CertifiedBound,
            ),
        };
        PlannerSettings {
            metric,
            rule,
            heading_scale: 1.0,
            ik,
            heuristic,
            weight: if self == Self::CovariantWeighted {
                Self::WEIGHT
            } else {
                1.0
            },
            ..PlannerSettings::default()
        }
    }
}

/// An arm, its joint covariance, a query and the lattice resolution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scenario<const N: usize> {
    /// A short name for tables and titles.
    pub name: &'static str,
    /// The arm (with its joint limits, if any).
    pub arm: PlanarArm<N>,
    /// Σ.
    pub sigma: Covariance<N>,
    /// The start pose.
    pub start: Pose,
    /// The goal pose (planned to the lattice point nearest it).
    pub goal: Pose,
    /// The lattice step `h`.
    pub resolution: f64,
    /// The posture inverse kinematics starts from to find the start configuration.
    pub posture: Joints<N>,
}

/// Why a scenario could not be built or compared.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PaperError {
    /// A bad arm or limits.
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
    /// A bad Σ.
    #[error(transparent)]
    Covariance(#[from] CovarianceError),
    /// The lattice could not be built, or the goal has no cell.
    #[error(transparent)]
    Lattice(#[from] Se2Error),
    /// The start configuration could not be found.
    #[error("no start configuration: {0}")]
    Start(Unusable),
    /// The goal is not a usable node.
    #[error("the goal is not usable: {0}")]
    Goal(Unusable),
    /// The measuring metric could not be built.
    #[error(transparent)]
    Metric(#[from] MetricError),
    /// A planner found no plan.
    #[error("{planner}: {error}")]
    Plan {
        /// Which planner.
        planner: &'static str,
        /// Why.
        error: PlanError,
    },
}

/// Σ of the paper's 4-link arms: standard deviations 1, 0.5, 0.25, 0.125 (the base joint the
/// noisiest, as on a cheap arm).
const FOUR_LINK_STD_DEVS: [f64; 4] = [1.0, 0.5, 0.25, 0.125];

impl Scenario<4> {
    /// The paper's arm 1, four equal links `[1, 1, 1, 1]`.
    ///
    /// # Errors
    ///
    /// Never, for these constants; the `Result` carries the checks of the constructors.
    pub fn arm1(limited: bool) -> Result<Self, PaperError> {
        Self::paper(
            if limited {
                "arm 1, limits ±160°"
            } else {
                "arm 1 (equal links)"
            },
            [1.0, 1.0, 1.0, 1.0],
            limited,
        )
    }

    /// The paper's arm 2, four links of varying length `[1.5, 1, 0.75, 0.5]`.
    ///
    /// # Errors
    ///
    /// Never, for these constants.
    pub fn arm2(limited: bool) -> Result<Self, PaperError> {
        Self::paper(
            if limited {
                "arm 2, limits ±160°"
            } else {
                "arm 2 (varying links)"
            },
            [1.5, 1.0, 0.75, 0.5],
            limited,
        )
    }

    /// The query `(0.55R, 0.3R, 90°) → (−0.55R, 0.3R, 90°)` (R the reach) at `h = 0.2`, with
    /// `|q2..q4| ≤ 160°` when `limited`.
    fn paper(name: &'static str, links: [f64; 4], limited: bool) -> Result<Self, PaperError> {
        let mut arm = PlanarArm::new(links)?;
        if limited {
            let limit = 160_f64.to_radians();
            arm = arm.with_limits(JointLimits::symmetric([PI, limit, limit, limit])?);
        }
        let reach = arm.reach();
        Ok(Self {
            name,
            arm,
            sigma: Covariance::from_std_devs(FOUR_LINK_STD_DEVS)?,
            start: Pose::new(0.55 * reach, 0.3 * reach, FRAC_PI_2),
            goal: Pose::new(-0.55 * reach, 0.3 * reach, FRAC_PI_2),
            resolution: 0.2,
            posture: Joints::from([0.0, 1.0, 1.0, 0.5]),
        })
    }
}

impl Scenario<3> {
    /// The 3-link arm `[1, 0.8, 0.6]`, Σ = diag(1, 0.5, 0.25)², `(1.2, 1.0, 90°) →
    /// (−1.2, 1.0, 90°)` at `h = 0.1`, elbow `q2 > 0`: on one elbow the joint-space geodesic is
    /// the exact optimum of the continuous problem.
    ///
    /// # Errors
    ///
    /// Never, for these constants.
    pub fn three_link() -> Result<Self, PaperError> {
        Ok(Self {
            name: "3-link arm",
            arm: PlanarArm::new([1.0, 0.8, 0.6])?,
            sigma: Covariance::from_std_devs([1.0, 0.5, 0.25])?,
            start: Pose::new(1.2, 1.0, FRAC_PI_2),
            goal: Pose::new(-1.2, 1.0, FRAC_PI_2),
            resolution: 0.1,
            posture: Joints::from([0.0, 1.0, 0.0]),
        })
    }
}

impl<const N: usize> Scenario<N> {
    /// The start configuration: canonical IK of the start pose from the scenario's posture.
    ///
    /// # Errors
    ///
    /// The [`Unusable`] reason when the start is not usable.
    pub fn start_joints(&self) -> Result<Joints<N>, Unusable> {
        self.arm.solve_canonical(
            &self.start,
            &self.posture,
            &self.sigma,
            &IkSettings::default(),
        )
    }

    /// The lattice of the scenario, `K` = 4 headings over `[−R, R]²`, anchored at the start so
    /// that the start is a lattice point; and the goal planned to, the lattice point nearest
    /// the scenario's goal.
    ///
    /// # Errors
    ///
    /// [`Se2Error`] when the lattice cannot be built or the goal lies outside it.
    pub fn lattice(&self) -> Result<(Se2Lattice, Pose), Se2Error> {
        let reach = self.arm.reach();
        let lattice = Se2Lattice::covering(
            self.resolution,
            Se2Lattice::PAPER_HEADINGS,
            [self.start.x, self.start.y],
            [-reach, reach],
            [-reach, reach],
        )?;
        let goal = lattice.pose(lattice.nearest(&self.goal)?);
        Ok((lattice, goal))
    }
}

/// The planners' paths for one scenario, measured on one scale.
#[derive(Clone, Debug)]
pub struct Comparison<const N: usize> {
    /// The start configuration (canonical IK of the start from the scenario's posture).
    pub start_joints: Joints<N>,
    /// The goal actually planned to: the lattice point nearest the scenario's goal.
    pub goal: Pose,
    /// Per planner, in the order of [`Planner::ALL`]: its plan and the plan's measures, the
    /// covariant cost taken on a canonical table under the trapezoid rule for all of them.
    pub results: Vec<(Planner, ArmPlan<N>, PathMeasures)>,
    /// Per planner, in the same order: the factor within which its search proved its own cost
    /// of the least under that cost. 1 for the optimal searches, ε for the weighted one, +∞
    /// where nothing is proven (an inadmissible heuristic, or seeded IK, whose costs depend on
    /// the route).
    pub bounds: Vec<f64>,
    /// For 3 links: the joint-space geodesic from the start to the goal configuration.
    pub geodesic: Option<f64>,
    /// The joint-space planner's plan to the same goal ([`joint_space_settings`]), and the
    /// least motion to it ([`PlanarArm::least_motion`]), which no plan can beat.
    pub joint_space: JointPlan<N>,
    /// The least Σ-length of any joint motion from the start configuration to the goal.
    pub least_sigma_length: f64,
}

/// The joint-space planner of the comparison: LRA\* (α = 1) on a joint lattice of 64 angles a
/// turn, its path shortened.
pub fn joint_space_settings() -> PlannerSettings {
    PlannerSettings {
        algorithm: Algorithm::Lra(1),
        space: Space::Joint,
        joint_steps: 64,
        shortcut: true,
        ..PlannerSettings::default()
    }
}

/// Plans `scenario` with each planner (each on a table of its own, so that the IK work counted
/// is its own) and measures the paths.
///
/// The lattice is anchored at the start so that the start is a lattice point; the goal is the
/// lattice point nearest the scenario's goal.
///
/// # Errors
///
/// [`PaperError`] naming what failed.
pub fn compare<const N: usize>(scenario: &Scenario<N>) -> Result<Comparison<N>, PaperError> {
    let settings = IkSettings::default();
    let start_joints = scenario.start_joints().map_err(PaperError::Start)?;
    let (lattice, goal) = scenario.lattice()?;
    let table = |policy| {
        ArmNodes::new(
            scenario.arm,
            scenario.sigma,
            lattice.clone(),
            policy,
            settings,
        )
    };
    let measuring = table(IkPolicy::Canonical {
        reference: start_joints,
    })?;
    let mut reference = ArmMetric::new(&measuring, EdgeCost::default())?;
    let (mut results, mut bounds) = (Vec::new(), Vec::new());
    for planner in Planner::ALL {
        let settings = planner.settings();
        let nodes = table(settings.ik.policy(start_joints))?;
        let (found, solutions) =
            plan_counted(&nodes, &settings, &scenario.start, &goal).map_err(|(error, _)| {
                PaperError::Plan {
                    planner: planner.label(),
                    error,
                }
            })?;
        let measures = PathMeasures::of(&found, &mut reference);
        results.push((planner, found, measures));
        bounds.push(solutions.last().map_or(f64::INFINITY, |s| s.bound));
    }
    let joint_space = plan_joint_space(
        &scenario.arm,
        &scenario.sigma,
        &Workspace::empty(),
        start_joints,
        &goal,
        &joint_space_settings(),
    )
    .map_err(|error| PaperError::Plan {
        planner: "joint space",
        error,
    })?;
    let least_sigma_length = scenario
        .arm
        .least_motion(&scenario.sigma, &start_joints, &goal)?
        .length;
    let geodesic = if N == 3 {
        let q_goal = measuring
            .node(lattice.cell_at(&goal)?)
            .map_err(PaperError::Goal)?
            .q;
        Some(scenario.sigma.norm(&wrap_joints(&(q_goal - start_joints))))
    } else {
        None
    };
    Ok(Comparison {
        start_joints,
        goal,
        results,
        bounds,
        geodesic,
        joint_space,
        least_sigma_length,
    })
}
