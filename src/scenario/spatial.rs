//! Spatial scenario files: a spatial arm (a built-in model, a DH table or a URDF file), 3-D
//! obstacles, poses and planner settings in TOML.

use std::path::Path;

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};

use serde::{Deserialize, Serialize};

use super::ScenarioError;
use super::format::Step;
use super::validate::Reader;
use crate::collision::{CollisionError, DEFAULT_RESOLUTION, Solid, SpatialWorkspace};
use crate::kinematics::spatial::{Dh, JointKind, SpatialArm, SpatialError, models, twist_between};
use crate::kinematics::{Covariance, IkSettings, JointLimits, Joints, shown};
use crate::lattice::{Orientations, Se3Lattice};
use crate::metric::{
    Endpoint, IkPolicy, QueryError, SpatialNodes, certified_constant, scaled_length,
};
use crate::planner::{
    Choice, PlanError, PlannerSettings, PolicyKind, RoadmapSettings, Space, Status, plan_spatial,
    plan_spatial_joint_space,
};
use crate::search::Stats;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    name: Option<String>,
    arm: ArmFile,
    sigma: SigmaFile,
    lattice: LatticeFile,
    start: PoseFile,
    goal: PoseFile,
    #[serde(default)]
    obstacles: Vec<SolidFile>,
    #[serde(default)]
    collision: CollisionFile,
    #[serde(default)]
    planner: crate::planner::SettingsFile,
    #[serde(default)]
    roadmap: RoadmapFile,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ArmFile {
    model: Option<String>,
    dh: Option<Vec<[f64; 4]>>,
    convention: Option<String>,
    tool: Option<[f64; 3]>,
    urdf: Option<String>,
    tip: Option<String>,
    limits: Option<Vec<[f64; 2]>>,
    posture: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SigmaFile {
    std_devs: Option<Vec<f64>>,
    matrix: Option<Vec<Vec<f64>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LatticeFile {
    step: f64,
    orientations: Option<String>,
    min: [f64; 3],
    max: [f64; 3],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PoseFile {
    position: [f64; 3],
    rpy: Option<[f64; 3]>,
    quaternion: Option<[f64; 4]>,
}

#[derive(Debug, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
enum SolidFile {
    Box {
        center: [f64; 3],
        size: [f64; 3],
        #[serde(default)]
        rpy: [f64; 3],
    },
    Sphere {
        center: [f64; 3],
        radius: f64,
    },
    Capsule {
        a: [f64; 3],
        b: [f64; 3],
        radius: f64,
    },
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct CollisionFile {
    radius: Option<f64>,
    resolution: Option<f64>,
    self_collision: Option<bool>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RoadmapFile {
    samples: Option<usize>,
    radius: Option<f64>,
}

/// A checked spatial scenario of an arm of `N` joints.
#[derive(Clone, Debug)]
pub struct SpatialProblem<const N: usize> {
    /// The scenario's name.
    pub name: String,
    /// The arm.
    pub arm: SpatialArm<N>,
    /// The joint covariance.
    pub sigma: Covariance<N>,
    /// The reference posture of canonical IK (and the start configuration's seed).
    pub posture: Joints<N>,
    /// The SE(3) lattice.
    pub lattice: Se3Lattice,
    /// The start pose, as written.
    pub start: Isometry3<f64>,
    /// The goal pose, as written.
    pub goal: Isometry3<f64>,
    /// Obstacles and the collision model.
    pub workspace: SpatialWorkspace,
    /// The planner settings.
    pub planning: PlannerSettings,
    /// How a joint-space plan builds its roadmap.
    pub roadmap: RoadmapSettings,
}

/// A spatial scenario: the arms of the models have 6 or 7 joints.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub enum SpatialScenario {
    /// A six-joint arm (the UR5).
    Six(Box<SpatialProblem<6>>),
    /// A seven-joint arm (the Panda, the iiwa).
    Seven(Box<SpatialProblem<7>>),
}

/// The arm a file describes, before its joint count is known.
enum AnyArm {
    Six(SpatialArm<6>),
    Seven(SpatialArm<7>),
}

impl SpatialScenario {
    /// Reads and checks the spatial scenario file at `path`; a URDF it names is read relative
    /// to the file's folder.
    ///
    /// # Errors
    ///
    /// [`ScenarioError`] naming the file, line and key.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let text = super::read_capped(path).map_err(|source| ScenarioError::Read {
            file: file.clone(),
            source,
        })?;
        Self::from_toml(&text, &file, path.parent().unwrap_or(Path::new(".")))
    }

    /// Parses and checks a spatial scenario from `text`; `origin` names it in errors, `folder`
    /// is where a URDF it names is looked for.
    ///
    /// # Errors
    ///
    /// [`ScenarioError`] naming `origin`, the line and the key.
    pub fn from_toml(text: &str, origin: &str, folder: &Path) -> Result<Self, ScenarioError> {
        let reader = Reader { text, origin };
        let file: File = reader.parse()?;
        match arm(&reader, &file, folder)? {
            AnyArm::Six(arm) => Ok(Self::Six(Box::new(problem(&reader, &file, arm)?))),
            AnyArm::Seven(arm) => Ok(Self::Seven(Box::new(problem(&reader, &file, arm)?))),
        }
    }

    /// The scenario's name.
    pub fn name(&self) -> &str {
        match self {
            Self::Six(problem) => &problem.name,
            Self::Seven(problem) => &problem.name,
        }
    }
}

fn arm(reader: &Reader<'_>, file: &File, folder: &Path) -> Result<AnyArm, ScenarioError> {
    let arm = &file.arm;
    let spatial =
        |key: &str, error: SpatialError| reader.invalid(&path!["arm", key], error.to_string());
    let given = [arm.model.is_some(), arm.dh.is_some(), arm.urdf.is_some()];
    if given.iter().filter(|&&g| g).count() != 1 {
        return Err(reader.invalid(
            &path!["arm"],
            "give exactly one of `model` (\"panda\", \"ur5\" or \"iiwa14\"), `dh` (rows [a, \
             alpha, d, offset], metres and degrees) and `urdf` (a file)",
        ));
    }
    if let Some(model) = &arm.model {
        return match model.as_str() {
            "panda" => Ok(AnyArm::Seven(models::panda())),
            "ur5" => Ok(AnyArm::Six(models::ur5())),
            "iiwa14" => Ok(AnyArm::Seven(models::iiwa14())),
            other => Err(reader.invalid(
                &path!["arm", "model"],
                format!("unknown model {other:?}: use \"panda\", \"ur5\" or \"iiwa14\""),
            )),
        };
    }
    if let Some(rows) = &arm.dh {
        let rows: Vec<Dh> = rows
            .iter()
            .map(|&[a, alpha, d, offset]| Dh {
                a,
                alpha: alpha.to_radians(),
                d,
                offset: offset.to_radians(),
            })
            .collect();
        let tool = arm.tool.unwrap_or([0.0; 3]);
        let tool = Isometry3::translation(tool[0], tool[1], tool[2]);
        let modified = match arm.convention.as_deref() {
            None | Some("standard") => false,
            Some("modified") => true,
            Some(other) => {
                return Err(reader.invalid(
                    &path!["arm", "convention"],
                    format!("unknown convention {other:?}: use \"standard\" or \"modified\""),
                ));
            }
        };
        if !(6..=7).contains(&rows.len()) {
            return Err(joint_count(reader, "dh", rows.len()));
        }
        let built = if rows.len() == 6 {
            dh_arm(&rows, modified, tool).map(AnyArm::Six)
        } else {
            dh_arm(&rows, modified, tool).map(AnyArm::Seven)
        };
        return built.map_err(|error| spatial("dh", error));
    }
    let urdf = arm.urdf.as_deref().unwrap_or_default();
    let path = folder.join(urdf);
    let tip = arm.tip.as_deref();
    match SpatialArm::<7>::from_urdf_file(&path, tip) {
        Ok(arm) => Ok(AnyArm::Seven(arm)),
        Err(SpatialError::WrongJointCount { found: 6, .. }) => {
            SpatialArm::<6>::from_urdf_file(&path, tip)
                .map(AnyArm::Six)
                .map_err(|error| spatial("urdf", error))
        }
        Err(SpatialError::WrongJointCount { found, .. }) => Err(joint_count(reader, "urdf", found)),
        Err(error) => Err(spatial("urdf", error)),
    }
}

/// The arm of the first `N` rows of a DH table.
fn dh_arm<const N: usize>(
    rows: &[Dh],
    modified: bool,
    tool: Isometry3<f64>,
) -> Result<SpatialArm<N>, SpatialError> {
    let rows: [Dh; N] = std::array::from_fn(|i| rows[i]);
    if modified {
        SpatialArm::from_modified_dh(&rows, tool)
    } else {
        SpatialArm::from_dh(&rows, tool)
    }
}

fn joint_count(reader: &Reader<'_>, key: &str, found: usize) -> ScenarioError {
    reader.out_of_range(
        &path!["arm", key],
        format!("{found} joints"),
        "spatial scenario arms have 6 or 7 joints",
    )
}

fn problem<const N: usize>(
    reader: &Reader<'_>,
    file: &File,
    mut arm: SpatialArm<N>,
) -> Result<SpatialProblem<N>, ScenarioError> {
    // Degrees for revolute joints, metres for prismatic ones.
    let kinds = arm.joints().map(|joint| joint.kind);
    let unit = |j: usize, value: f64| match kinds[j] {
        JointKind::Revolute => value.to_radians(),
        _ => value,
    };
    if let Some(limits) = &file.arm.limits {
        reader.per_joint(&path!["arm", "limits"], limits.len(), N)?;
        let lower = std::array::from_fn(|j| unit(j, limits[j][0]));
        let upper = std::array::from_fn(|j| unit(j, limits[j][1]));
        let limits = JointLimits::new(lower, upper)
            .map_err(|error| reader.invalid(&path!["arm", "limits"], error.to_string()))?;
        arm = arm.with_limits(limits);
    }
    let posture = match &file.arm.posture {
        Some(posture) => {
            reader.per_joint(&path!["arm", "posture"], posture.len(), N)?;
            for (i, &angle) in posture.iter().enumerate() {
                reader.finite(&path!["arm", "posture", i], angle)?;
            }
            Joints::from_fn(|j, _| unit(j, posture[j]))
        }
        None => default_posture::<N>(file),
    };
    Ok(SpatialProblem {
        name: file
            .name
            .clone()
            .unwrap_or_else(|| reader.origin.to_owned()),
        sigma: sigma(reader, file)?,
        lattice: lattice(reader, file)?,
        start: pose(reader, "start", &file.start)?,
        goal: pose(reader, "goal", &file.goal)?,
        workspace: workspace(reader, file)?,
        planning: reader.planning(&file.planner, N)?,
        roadmap: roadmap(reader, file)?,
        arm,
        posture,
    })
}

/// The model's reference posture, or zero.
fn default_posture<const N: usize>(file: &File) -> Joints<N> {
    let reference: &[f64] = match file.arm.model.as_deref() {
        Some("panda") => &models::PANDA_READY,
        Some("ur5") => &models::UR5_HOME,
        Some("iiwa14") => &models::IIWA_READY,
        _ => &[],
    };
    Joints::from_fn(|j, _| reference.get(j).copied().unwrap_or(0.0))
}

fn sigma<const N: usize>(reader: &Reader<'_>, file: &File) -> Result<Covariance<N>, ScenarioError> {
    let covariance = match (&file.sigma.std_devs, &file.sigma.matrix) {
        (Some(std_devs), None) => {
            reader.per_joint(&path!["sigma", "std_devs"], std_devs.len(), N)?;
            for (i, &s) in std_devs.iter().enumerate() {
                reader.positive(&path!["sigma", "std_devs", i], s)?;
            }
            Covariance::from_std_devs(std::array::from_fn(|j| std_devs[j]))
        }
        (None, Some(matrix)) => {
            reader.per_joint(&path!["sigma", "matrix"], matrix.len(), N)?;
            for (i, row) in matrix.iter().enumerate() {
                reader.per_joint(&path!["sigma", "matrix", i], row.len(), N)?;
            }
            Covariance::from_row_slice(&matrix.concat())
        }
        _ => {
            return Err(reader.invalid(
                &path!["sigma"],
                "give exactly one of `std_devs` (a list) and `matrix` (a list of rows)",
            ));
        }
    };
    covariance.map_err(|error| reader.invalid(&path!["sigma"], error.to_string()))
}

fn lattice(reader: &Reader<'_>, file: &File) -> Result<Se3Lattice, ScenarioError> {
    let lattice = &file.lattice;
    reader.positive(&path!["lattice", "step"], lattice.step)?;
    let spec = lattice.orientations.as_deref().unwrap_or("yaw:8");
    let bad = || {
        reader.invalid(
            &path!["lattice", "orientations"],
            format!("{spec:?}: write \"yaw:K\" (K headings about a tool axis pointing down, K >= 3) or \"hopf:L\" (the Hopf grid of SO(3), level L = 0 to 2)"),
        )
    };
    let orientations = match spec.split_once(':') {
        Some(("yaw", k)) => k
            .parse()
            .ok()
            .and_then(|k| Orientations::yaw_only(k).ok())
            .ok_or_else(bad)?,
        Some(("hopf", l)) => l
            .parse()
            .ok()
            .and_then(|l| Orientations::hopf(l).ok())
            .ok_or_else(bad)?,
        _ => return Err(bad()),
    };
    for (key, corner) in [("min", lattice.min), ("max", lattice.max)] {
        for (i, &value) in corner.iter().enumerate() {
            reader.finite(&path!["lattice", key, i], value)?;
        }
    }
    let cells: f64 = (0..3)
        .map(|axis| ((lattice.max[axis] - lattice.min[axis]) / lattice.step).floor() + 1.0)
        .product::<f64>()
        * orientations.len() as f64;
    if cells > super::MAX_CELLS as f64 * 8.0 {
        return Err(reader.out_of_range(
            &path!["lattice", "step"],
            shown(lattice.step),
            &format!(
                "the lattice would have {cells:.3e} cells, at most {} are allowed: coarsen the \
                 step, use fewer orientations or narrow the bounds",
                super::MAX_CELLS * 8
            ),
        ));
    }
    Se3Lattice::new(lattice.min, lattice.max, lattice.step, orientations)
        .map_err(|error| reader.invalid(&path!["lattice"], error.to_string()))
}

fn pose(reader: &Reader<'_>, key: &str, pose: &PoseFile) -> Result<Isometry3<f64>, ScenarioError> {
    for (i, &value) in pose.position.iter().enumerate() {
        reader.finite(&path![key, "position", i], value)?;
    }
    let rotation = match (pose.rpy, pose.quaternion) {
        (Some(rpy), None) => {
            for (i, &value) in rpy.iter().enumerate() {
                reader.finite(&path![key, "rpy", i], value)?;
            }
            let [roll, pitch, yaw] = rpy.map(f64::to_radians);
            UnitQuaternion::from_euler_angles(roll, pitch, yaw)
        }
        (None, Some([w, i, j, k])) => {
            let quaternion = Quaternion::new(w, i, j, k);
            let norm = quaternion.norm();
            if !(norm.is_finite() && norm > 1e-9) {
                return Err(reader.invalid(
                    &path![key, "quaternion"],
                    "a quaternion [w, x, y, z] must be finite and non-zero",
                ));
            }
            UnitQuaternion::new_normalize(quaternion)
        }
        (None, None) => UnitQuaternion::identity(),
        (Some(_), Some(_)) => {
            return Err(reader.invalid(
                &path![key],
                "give at most one of `rpy` (degrees) and `quaternion` ([w, x, y, z])",
            ));
        }
    };
    Ok(Isometry3::from_parts(
        Translation3::from(Vector3::from(pose.position)),
        rotation,
    ))
}

fn workspace(reader: &Reader<'_>, file: &File) -> Result<SpatialWorkspace, ScenarioError> {
    let obstacles = file
        .obstacles
        .iter()
        .map(|solid| match solid {
            SolidFile::Box { center, size, rpy } => {
                let [roll, pitch, yaw] = rpy.map(f64::to_radians);
                Solid::Box {
                    pose: Isometry3::from_parts(
                        Translation3::from(Vector3::from(*center)),
                        UnitQuaternion::from_euler_angles(roll, pitch, yaw),
                    ),
                    half_extents: size.map(|s| s / 2.0),
                }
            }
            SolidFile::Sphere { center, radius } => Solid::Sphere {
                centre: *center,
                radius: *radius,
            },
            SolidFile::Capsule { a, b, radius } => Solid::Capsule {
                a: *a,
                b: *b,
                radius: *radius,
            },
        })
        .collect();
    let collision = &file.collision;
    let error = |error: CollisionError| match error {
        CollisionError::NonFinite { obstacle }
        | CollisionError::NonPositiveSize { obstacle, .. } => {
            reader.invalid(&path!["obstacles", obstacle], error.to_string())
        }
        CollisionError::InvalidResolution { value } => reader.out_of_range(
            &path!["collision", "resolution"],
            shown(value),
            "metres, finite and > 0",
        ),
        other => reader.out_of_range(
            &path!["collision", "radius"],
            other.to_string(),
            "metres, finite and >= 0",
        ),
    };
    let resolution = collision.resolution.unwrap_or(DEFAULT_RESOLUTION);
    if resolution < super::MIN_COLLISION_RESOLUTION {
        return Err(reader.out_of_range(
            &path!["collision", "resolution"],
            shown(resolution),
            &format!("metres, at least {}", super::MIN_COLLISION_RESOLUTION),
        ));
    }
    SpatialWorkspace::new(obstacles, collision.radius.unwrap_or(0.05))
        .and_then(|w| w.with_resolution(resolution))
        .map(|w| w.with_self_collision(collision.self_collision.unwrap_or(true)))
        .map_err(error)
}

fn roadmap(reader: &Reader<'_>, file: &File) -> Result<RoadmapSettings, ScenarioError> {
    let mut settings = RoadmapSettings::default();
    if let Some(samples) = file.roadmap.samples {
        if !(10..=1_000_000).contains(&samples) {
            return Err(reader.out_of_range(
                &path!["roadmap", "samples"],
                samples,
                "an integer from 10 to 1000000",
            ));
        }
        settings.samples = samples;
    }
    if let Some(radius) = file.roadmap.radius {
        reader.positive(&path!["roadmap", "radius"], radius)?;
        settings.radius = Some(radius);
    }
    Ok(settings)
}

/// A node of a spatial path: the end effector's position and orientation, and the arm's
/// configuration.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SpatialWaypoint {
    /// Position, metres.
    pub position: [f64; 3],
    /// Orientation as scenario files write it: roll, pitch, yaw in degrees, fixed axes
    /// (`R = Rz(yaw) Ry(pitch) Rx(roll)`).
    pub rpy: [f64; 3],
    /// The configuration: radians for revolute joints, metres for prismatic ones.
    pub q: Vec<f64>,
}

impl SpatialWaypoint {
    fn of<const N: usize>(arm: &SpatialArm<N>, q: &Joints<N>) -> Self {
        let pose = arm.pose(q);
        let (roll, pitch, yaw) = pose.rotation.euler_angles();
        let p = pose.translation.vector;
        Self {
            position: [p.x, p.y, p.z],
            rpy: [roll, pitch, yaw].map(f64::to_degrees),
            q: q.iter().copied().collect(),
        }
    }
}

/// What planning a [`SpatialProblem`] found, as the `plan` example prints it (`Display`) or
/// writes it (`--json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SpatialSolution {
    /// The scenario's name.
    pub scenario: String,
    /// Whether a path was found.
    pub solved: bool,
    /// How the search ended.
    pub status: Status,
    /// Where it searched: the SE(3) lattice (`task`) or a joint-space roadmap (`joint`).
    pub space: &'static str,
    /// The path's cost under the metric the search minimised, when solved.
    pub cost: Option<f64>,
    /// The path from start to goal; empty when not solved.
    pub path: Vec<SpatialWaypoint>,
    /// Σ-length of the joint path executed, when solved.
    pub executed_sigma_length: Option<f64>,
    /// A certified lower bound on the Σ-length of any motion from the start pose to the goal
    /// pose: `c·sqrt(|Δp|² + θ²)` ([`certified_constant`](crate::metric::certified_constant) at
    /// 1 m/rad).
    pub certified_lower: f64,
    /// Joint space: the least Σ-length of a straight motion from the start configuration to a
    /// goal configuration found, obstacles ignored.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub least_found: Option<f64>,
    /// Every counter the search keeps.
    pub stats: Stats,
    /// Configurations tested for collision: in task space at nodes (the query's included) and
    /// along edges; in joint space while the roadmap was built and searched, when solved (0
    /// otherwise: a failed roadmap search does not return the count).
    pub collision_checks: u64,
    /// The planner settings used.
    pub settings: PlannerSettings,
}

impl<const N: usize> SpatialProblem<N> {
    /// The start configuration: canonical IK of the start pose from the posture.
    ///
    /// # Errors
    ///
    /// [`PlanError::SpatialQuery`] when the start pose is not reachable.
    pub fn start_configuration(&self) -> Result<Joints<N>, PlanError> {
        self.arm
            .solve_canonical(
                &self.start,
                &self.posture,
                &self.sigma,
                &IkSettings::default(),
            )
            .map_err(|reason| {
                PlanError::SpatialQuery(QueryError::Unusable {
                    endpoint: Endpoint::Start,
                    pose: self.start,
                    reason,
                })
            })
    }

    /// Plans the problem as its `[planner]` table says: on the SE(3) lattice
    /// ([`plan_spatial`], the IK policy canonical from the posture, or seeded from the start
    /// configuration), or in joint space on a roadmap ([`plan_spatial_joint_space`]), among the
    /// obstacles. A search that ends without a path is a solution that says so, with its
    /// statistics.
    ///
    /// # Errors
    ///
    /// [`PlanError`]: an endpoint that is not a usable lattice node, settings a spatial plan
    /// does not take, a roadmap that cannot be built.
    pub fn solve(&self) -> Result<SpatialSolution, PlanError> {
        let settings = self.planning;
        let start_q = self.start_configuration()?;
        let (c, r) = (certified_constant(&self.arm, &self.sigma, 1.0), 1.0);
        let certified_lower = c * scaled_length(&twist_between(&self.start, &self.goal), r);
        let unsolved = |status, stats, collision_checks| SpatialSolution {
            scenario: self.name.clone(),
            solved: false,
            status,
            space: settings.space.name(),
            cost: None,
            path: Vec::new(),
            executed_sigma_length: None,
            certified_lower,
            least_found: None,
            stats,
            collision_checks,
            settings,
        };
        let (joints, cost, stats, collision_checks, least_found) = match settings.space {
            Space::Task => {
                let policy = match settings.ik {
                    PolicyKind::Seeded => IkPolicy::Seeded { start: start_q },
                    _ => IkPolicy::Canonical {
                        reference: self.posture,
                    },
                };
                let nodes = SpatialNodes::new(
                    self.arm,
                    self.sigma,
                    self.lattice.clone(),
                    policy,
                    IkSettings::default(),
                )?
                .with_workspace(self.workspace.clone());
                match plan_spatial(&nodes, &settings, &self.start, &self.goal) {
                    Ok(plan) => (
                        plan.joints,
                        plan.cost,
                        plan.stats,
                        nodes.stats().collision_checks,
                        None,
                    ),
                    Err(PlanError::SpatialSearch(error)) => {
                        let stats = error.stats().copied().unwrap_or_default();
                        let status =
                            Status::ending(&error).ok_or(PlanError::SpatialSearch(error))?;
                        let checks = nodes.stats().collision_checks;
                        return Ok(unsolved(status, stats, checks));
                    }
                    Err(error) => return Err(error),
                }
            }
            Space::Joint => {
                let found = plan_spatial_joint_space(
                    &self.arm,
                    &self.sigma,
                    Some(&self.workspace),
                    &start_q,
                    &self.goal,
                    &settings,
                    &self.roadmap,
                );
                match found {
                    Ok(plan) => (
                        plan.joints,
                        plan.cost,
                        plan.stats,
                        plan.collision_checks,
                        Some(plan.least_found),
                    ),
                    Err(PlanError::RoadmapSearch(error)) => {
                        let stats = error.stats().copied().unwrap_or_default();
                        let status =
                            Status::ending(&error).ok_or(PlanError::RoadmapSearch(error))?;
                        return Ok(unsolved(status, stats, 0));
                    }
                    Err(error) => return Err(error),
                }
            }
        };
        Ok(SpatialSolution {
            scenario: self.name.clone(),
            solved: true,
            status: Status::Solved,
            space: settings.space.name(),
            cost: Some(cost),
            executed_sigma_length: Some(self.arm.path_sigma_length(&self.sigma, &joints)),
            path: joints
                .iter()
                .map(|q| SpatialWaypoint::of(&self.arm, q))
                .collect(),
            certified_lower,
            least_found,
            stats,
            collision_checks,
            settings,
        })
    }
}

/// The result, the bound, the path (positions in metres, orientations and joints in degrees)
/// and the work done.
impl std::fmt::Display for SpatialSolution {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.cost {
            Some(cost) => writeln!(
                f,
                "solved ({} space): cost {cost:.6} over {} edges",
                self.space,
                self.path.len().saturating_sub(1)
            )?,
            None => writeln!(f, "not solved ({} space): {}", self.space, self.status)?,
        }
        if let Some(executed) = self.executed_sigma_length {
            write!(f, "executed Σ-length {executed:.4}")?;
            if self.certified_lower > 0.0 {
                write!(
                    f,
                    ": {:.3}× the certified lower bound ({:.4})",
                    executed / self.certified_lower,
                    self.certified_lower
                )?;
            }
            if let Some(least) = self.least_found {
                write!(
                    f,
                    ", {:.3}× the best straight motion to a goal configuration found \
                     ({least:.4}, obstacles ignored)",
                    executed / least
                )?;
            }
            writeln!(f)?;
        }
        // Rounded first, so that rounding noise below the last digit shows no minus sign.
        let fixed = |values: &mut dyn Iterator<Item = f64>, digits: i32| {
            let scale = 10_f64.powi(digits);
            let shown: Vec<String> = values
                .map(|v| format!("{:.*}", digits as usize, (v * scale).round() / scale + 0.0))
                .collect();
            shown.join(", ")
        };
        for waypoint in &self.path {
            writeln!(
                f,
                "  ({}) m, rpy ({})°  q = [{}]°",
                fixed(&mut waypoint.position.iter().copied(), 4),
                fixed(&mut waypoint.rpy.iter().copied(), 1),
                fixed(&mut waypoint.q.iter().map(|a| a.to_degrees()), 2)
            )?;
        }
        write!(
            f,
            "{} expansions, {} edge evaluations, {} collision checks in {:.3} ms",
            self.stats.expansions,
            self.stats.edge_evaluations,
            self.collision_checks,
            self.stats.elapsed.as_secs_f64() * 1e3
        )
    }
}
