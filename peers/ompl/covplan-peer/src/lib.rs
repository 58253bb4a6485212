//! covplan's side of the OMPL peer harness: a scenario file's joint-space problem behind a C
//! interface (`covplan_peer.h`), so that OMPL's planners search exactly the problem covplan's
//! joint-space planner does.
//!
//! Everything that decides the answer is covplan's own code, called, not copied: the scenario
//! file's reader and checks, the start configuration (canonical inverse kinematics from the
//! posture, as `Problem::solve` computes it), the collision rules (`Workspace::collision` and
//! `Workspace::motion_collision`, so a motion is checked as densely as covplan checks its own),
//! the joint limits, the Σ-length of a straight joint motion, the goal pose's self-motion set
//! (`PlanarArm::complete`), the certified task-space lower bound (a cost-to-go OMPL's informed
//! planners may use) and the obstacle-free least motion (`PlanarArm::least_motion`). Records are
//! written with covplan's `sweep::Record`, so `sweep --merge` reads them beside covplan's.
//!
//! A motion between two configurations is the straight joint segment that OMPL interpolates:
//! joints without limits turn the shorter way round, limited joints move within their range.

use std::ffi::{CStr, CString, c_char, c_int};
use std::io::Write as _;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use covplan::collision::Workspace;
use covplan::kinematics::{Covariance, Joints, PlanarArm, Pose, wrap_angle};
use covplan::metric::{certified_bound_constant, weighted_length};
use covplan::scenario::{MAX_LINKS, Problem};
use covplan::sweep::{Record, machine};

/// The heading scale of the certified bound, metres per radian (any positive value is valid).
const HEADING_SCALE: f64 = 1.0;

/// How far a path's last configuration may put the end effector from the goal pose (metres and
/// radians): goal configurations come from closed-form inverse kinematics, exact to rounding.
const GOAL_TOLERANCE: f64 = 1e-9;

/// A scenario's joint-space problem for an arm of any supported size.
trait Model: Send + Sync {
    fn joints(&self) -> usize;
    fn start(&self, out: &mut [f64]);
    /// Whether the joint turns freely (no limits, or limits a whole turn apart), and its range.
    fn range(&self, joint: usize) -> (bool, f64, f64);
    fn sigma(&self, row_major: &mut [f64]);
    fn state_free(&self, q: &[f64], counters: &Counters) -> bool;
    fn motion_free(&self, from: &[f64], to: &[f64], counters: &Counters) -> bool;
    fn distance(&self, a: &[f64], b: &[f64]) -> f64;
    fn goal_configurations(&self, free: &[f64], out: &mut [f64]) -> usize;
    fn goal_bound(&self, q: &[f64]) -> f64;
    /// How far the end effector at `q` is from the goal pose, `|Δx|_W`.
    fn goal_error(&self, q: &[f64]) -> f64;
    fn least_motion(&self) -> Option<f64>;
}

/// The problem for an arm of `N` links.
struct Query<const N: usize> {
    arm: PlanarArm<N>,
    sigma: Covariance<N>,
    workspace: Workspace,
    start: Joints<N>,
    goal: Pose,
    wraps: [bool; N],
    lower: [f64; N],
    upper: [f64; N],
    bound: f64,
}

impl<const N: usize> Query<N> {
    fn new(problem: &Problem) -> Result<Self, String> {
        let planner = problem.planner::<N>().map_err(|e| e.to_string())?;
        let query = planner
            .prepare(problem.start(), problem.goal())
            .map_err(|e| e.to_string())?;
        let arm = *query.nodes.arm();
        let sigma = *query.nodes.sigma();
        if !sigma.is_diagonal() {
            // Joints wrapped one by one, then measured in a correlated Σ, break the triangle
            // inequality that OMPL's nearest-neighbour structures and heuristics rely on.
            return Err(
                "the OMPL peer takes a diagonal Σ (std_devs) only: with correlations \
                        the wrapped Σ-distance is not a metric"
                    .into(),
            );
        }
        let (mut wraps, mut lower, mut upper) = (
            [true; N],
            [-std::f64::consts::PI; N],
            [std::f64::consts::PI; N],
        );
        if let Some(limits) = arm.limits() {
            for joint in 0..N {
                let (low, high) = (limits.lower()[joint], limits.upper()[joint]);
                // covplan's rule (`least_motion`, the joint lattice): a range of a whole turn wraps.
                if !(low <= -std::f64::consts::PI && high >= std::f64::consts::PI) {
                    wraps[joint] = false;
                    lower[joint] = low;
                    upper[joint] = high;
                }
            }
        }
        let start = Joints::<N>::from_fn(|joint, _| {
            let angle = query.start_joints[joint];
            if wraps[joint] {
                wrap_angle(angle)
            } else {
                angle
            }
        });
        Ok(Self {
            bound: certified_bound_constant(&arm, &sigma, HEADING_SCALE),
            arm,
            sigma,
            workspace: problem.workspace().clone(),
            start,
            goal: problem.goal(),
            wraps,
            lower,
            upper,
        })
    }

    fn joints_of(q: &[f64]) -> Joints<N> {
        Joints::<N>::from_fn(|joint, _| q[joint])
    }

    /// The straight motion from `a` to `b`: joints that wrap the shorter way round.
    fn delta(&self, a: &Joints<N>, b: &Joints<N>) -> Joints<N> {
        Joints::<N>::from_fn(|joint, _| {
            let d = b[joint] - a[joint];
            if self.wraps[joint] { wrap_angle(d) } else { d }
        })
    }

    fn free(&self, q: &Joints<N>, counters: &Counters) -> bool {
        counters.checks.fetch_add(1, Ordering::Relaxed);
        q.iter().all(|angle| angle.is_finite())
            && self.arm.check_limits(q).is_ok()
            && self.workspace.collision(&self.arm, q).is_none()
    }
}

impl<const N: usize> Model for Query<N> {
    fn joints(&self) -> usize {
        N
    }

    fn start(&self, out: &mut [f64]) {
        out.copy_from_slice(self.start.as_slice());
    }

    fn range(&self, joint: usize) -> (bool, f64, f64) {
        (self.wraps[joint], self.lower[joint], self.upper[joint])
    }

    fn sigma(&self, row_major: &mut [f64]) {
        for row in 0..N {
            for column in 0..N {
                row_major[row * N + column] = self.sigma.matrix()[(row, column)];
            }
        }
    }

    fn state_free(&self, q: &[f64], counters: &Counters) -> bool {
        let started = Instant::now();
        let free = self.free(&Self::joints_of(q), counters);
        counters.time(started);
        free
    }

    fn motion_free(&self, from: &[f64], to: &[f64], counters: &Counters) -> bool {
        let started = Instant::now();
        counters.motions.fetch_add(1, Ordering::Relaxed);
        let (from, to) = (Self::joints_of(from), Self::joints_of(to));
        let free = self.free(&to, counters) && {
            let delta = self.delta(&from, &to);
            // `motion_collision` turns every joint the shorter way round: a limited joint that
            // moves half a turn or more is checked in two halves, each less than half a turn.
            let halves = delta.iter().any(|d| d.abs() >= std::f64::consts::PI);
            let middle = from + delta * 0.5;
            let pieces: &[(Joints<N>, Joints<N>)] = if halves {
                &[(from, middle), (middle, from + delta)]
            } else {
                &[(from, from + delta)]
            };
            (!halves || self.free(&middle, counters))
                && pieces.iter().all(|(a, b)| {
                    let (contact, checked) = self.workspace.motion_collision(&self.arm, a, b);
                    counters
                        .checks
                        .fetch_add(u64::from(checked), Ordering::Relaxed);
                    contact.is_none()
                })
        };
        counters.time(started);
        free
    }

    fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
        self.sigma
            .norm(&self.delta(&Self::joints_of(a), &Self::joints_of(b)))
    }

    fn goal_configurations(&self, free: &[f64], out: &mut [f64]) -> usize {
        let mut count = 0;
        for q in self.arm.complete(&self.goal, free).into_iter().flatten() {
            if self.arm.check_limits(&q).is_ok() {
                out[count * N..(count + 1) * N].copy_from_slice(q.as_slice());
                count += 1;
            }
        }
        count
    }

    fn goal_bound(&self, q: &[f64]) -> f64 {
        self.bound * self.goal_error(q)
    }

    fn goal_error(&self, q: &[f64]) -> f64 {
        let d = self.arm.pose(&Self::joints_of(q)).difference(&self.goal);
        weighted_length(&d, HEADING_SCALE)
    }

    fn least_motion(&self) -> Option<f64> {
        self.arm
            .least_motion(&self.sigma, &self.start, &self.goal)
            .ok()
            .map(|least| least.length)
    }
}

/// Work done by the collision tests since the counters were reset.
#[derive(Default)]
struct Counters {
    /// Configurations tested.
    checks: AtomicU64,
    /// Motions tested.
    motions: AtomicU64,
    /// Time in the tests, nanoseconds.
    nanos: AtomicU64,
}

impl Counters {
    fn time(&self, started: Instant) {
        let nanos = u64::try_from(started.elapsed().as_nanos()).unwrap_or(u64::MAX);
        self.nanos.fetch_add(nanos, Ordering::Relaxed);
    }
}

/// An open scenario: what `covplan_peer_open` returns.
pub struct Peer {
    model: Box<dyn Model>,
    /// The problem's name as covplan's sweep records a joint-space plan of the file.
    problem: CString,
    /// The obstacle-free least motion, computed once.
    least: Option<f64>,
    counters: Counters,
}

/// A run of a peer planner, to be written as covplan's sweep record.
#[repr(C)]
pub struct PeerRecord {
    /// The job's number in the merged sweep.
    pub job: u64,
    /// The planner's name.
    pub planner: *const c_char,
    /// The random seed the run was started with.
    pub seed: u64,
    /// The repetition.
    pub run: u32,
    /// Nonzero when a path to the goal was found.
    pub solved: c_int,
    /// The Σ-length of the planner's path, before simplification (NaN when not solved).
    pub cost: f64,
    /// The Σ-length of the path after simplification: the motion executed (NaN when not
    /// solved).
    pub executed: f64,
    /// The path's number of motions.
    pub path_edges: u64,
    /// Wall-clock time of the run, seconds (planning and simplifying).
    pub time_total: f64,
    /// When the planner had its first path, seconds (NaN when none).
    pub time_first_solution: f64,
    /// States in the planner's tree or roadmap at the end.
    pub vertices: u64,
    /// Why the run failed, or null.
    pub error: *const c_char,
    /// The peer's name and version, such as `ompl 1.5.2`.
    pub version: *const c_char,
}

/// Copies `message` into the caller's buffer, cut to fit and terminated.
///
/// # Safety
///
/// `buffer` is null or has room for `capacity` bytes.
unsafe fn report(buffer: *mut c_char, capacity: usize, message: &str) {
    if buffer.is_null() || capacity == 0 {
        return;
    }
    let mut end = message.len().min(capacity - 1);
    while !message.is_char_boundary(end) {
        end -= 1;
    }
    let bytes = &message.as_bytes()[..end];
    // SAFETY: the caller gives room for `capacity` bytes, and `bytes.len() < capacity`.
    unsafe {
        std::ptr::copy_nonoverlapping(bytes.as_ptr().cast::<c_char>(), buffer, bytes.len());
        *buffer.add(bytes.len()) = 0;
    }
}

/// The configuration at `q`, `joints` angles.
///
/// # Safety
///
/// `q` points to `joints` values.
unsafe fn angles<'a>(q: *const f64, joints: usize) -> &'a [f64] {
    // SAFETY: as the caller promises.
    unsafe { std::slice::from_raw_parts(q, joints) }
}

/// `work()`, or `otherwise` if it panics: a panic must not unwind into OMPL's C++ frames.
fn guarded<T>(otherwise: T, work: impl FnOnce() -> T) -> T {
    catch_unwind(AssertUnwindSafe(work)).unwrap_or(otherwise)
}

fn open(path: &Path) -> Result<Peer, String> {
    let problem = Problem::load(path).map_err(|e| e.to_string())?;
    let links = problem.links().len();
    let model: Box<dyn Model> = match links {
        3 => Box::new(Query::<3>::new(&problem)?),
        4 => Box::new(Query::<4>::new(&problem)?),
        5 => Box::new(Query::<5>::new(&problem)?),
        6 => Box::new(Query::<6>::new(&problem)?),
        7 => Box::new(Query::<7>::new(&problem)?),
        8 => Box::new(Query::<8>::new(&problem)?),
        _ => {
            return Err(format!(
                "an arm of {links} links: 3 to {MAX_LINKS} are supported"
            ));
        }
    };
    let stem = path.file_stem().map_or_else(
        || path.display().to_string(),
        |s| s.to_string_lossy().into_owned(),
    );
    Ok(Peer {
        least: model.least_motion(),
        model,
        problem: CString::new(format!("{stem}@joint")).map_err(|e| e.to_string())?,
        counters: Counters::default(),
    })
}

/// Opens the scenario file at `path`. Returns null, with the reason in `error`, when the file
/// cannot be read or planned.
///
/// # Safety
///
/// `path` is a NUL-terminated string; `error` is null or has room for `error_len` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn covplan_peer_open(
    path: *const c_char,
    error: *mut c_char,
    error_len: usize,
) -> *mut Peer {
    // SAFETY: as the caller promises.
    let path = unsafe { CStr::from_ptr(path) }
        .to_string_lossy()
        .into_owned();
    match catch_unwind(|| open(Path::new(&path))) {
        Ok(Ok(peer)) => Box::into_raw(Box::new(peer)),
        Ok(Err(message)) => {
            // SAFETY: as the caller promises.
            unsafe { report(error, error_len, &message) };
            std::ptr::null_mut()
        }
        Err(_) => {
            // SAFETY: as the caller promises.
            unsafe { report(error, error_len, "covplan panicked reading the scenario") };
            std::ptr::null_mut()
        }
    }
}

/// Closes a scenario opened by `covplan_peer_open`.
///
/// # Safety
///
/// `peer` came from `covplan_peer_open` and is not used again (null is ignored).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn covplan_peer_close(peer: *mut Peer) {
    if !peer.is_null() {
        // SAFETY: as the caller promises.
        drop(unsafe { Box::from_raw(peer) });
    }
}

/// The number of joints.
///
/// # Safety
///
/// `peer` is open.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn covplan_peer_joints(peer: *const Peer) -> usize {
    // SAFETY: as the caller promises.
    unsafe { &*peer }.model.joints()
}

/// The problem's name in covplan's sweep records (`STEM@joint`), valid while `peer` is open.
///
/// # Safety
///
/// `peer` is open.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn covplan_peer_problem(peer: *const Peer) -> *const c_char {
    // SAFETY: as the caller promises.
    unsafe { &*peer }.problem.as_ptr()
}

/// Writes the start configuration into `q` (joints that wrap in (−π, π]).
///
/// # Safety
///
/// `peer` is open; `q` has room for its joints.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn covplan_peer_start(peer: *const Peer, q: *mut f64) {
    // SAFETY: as the caller promises.
    let peer = unsafe { &*peer };
    let joints = peer.model.joints();
    // SAFETY: as the caller promises.
    peer.model
        .start(unsafe { std::slice::from_raw_parts_mut(q, joints) });
}

/// A joint's range: returns nonzero when it wraps (its range is then (−π, π]); `lower` and
/// `upper` receive the range.
///
/// # Safety
///
/// `peer` is open, `joint` is below its joints, `lower` and `upper` are valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn covplan_peer_joint_range(
    peer: *const Peer,
    joint: usize,
    lower: *mut f64,
    upper: *mut f64,
) -> c_int {
    // SAFETY: as the caller promises.
    let (wraps, low, high) = unsafe { &*peer }.model.range(joint);
    // SAFETY: as the caller promises.
    unsafe {
        *lower = low;
        *upper = high;
    }
    c_int::from(wraps)
}

/// Writes Σ, row-major, into `out`.
///
/// # Safety
///
/// `peer` is open; `out` has room for joints² values.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn covplan_peer_sigma(peer: *const Peer, out: *mut f64) {
    // SAFETY: as the caller promises.
    let peer = unsafe { &*peer };
    let n = peer.model.joints();
    // SAFETY: as the caller promises.
    peer.model
        .sigma(unsafe { std::slice::from_raw_parts_mut(out, n * n) });
}

/// Nonzero when `q` is within the joint limits and free of collision (covplan's rules).
///
/// # Safety
///
/// `peer` is open; `q` holds its joints.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn covplan_peer_state_free(peer: *const Peer, q: *const f64) -> c_int {
    // SAFETY: as the caller promises.
    let peer = unsafe { &*peer };
    // SAFETY: as the caller promises.
    let q = unsafe { angles(q, peer.model.joints()) };
    guarded(0, || c_int::from(peer.model.state_free(q, &peer.counters)))
}

/// Nonzero when `to` is free and the straight motion from `from` to it is free of collision,
/// checked as covplan checks its own motions (`from` is taken to be free).
///
/// # Safety
///
/// `peer` is open; `from` and `to` hold its joints.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn covplan_peer_motion_free(
    peer: *const Peer,
    from: *const f64,
    to: *const f64,
) -> c_int {
    // SAFETY: as the caller promises.
    let peer = unsafe { &*peer };
    let n = peer.model.joints();
    // SAFETY: as the caller promises.
    let (from, to) = unsafe { (angles(from, n), angles(to, n)) };
    guarded(0, || {
        c_int::from(peer.model.motion_free(from, to, &peer.counters))
    })
}

/// The Σ-length `sqrt(ΔqᵀΣΔq)` of the straight motion from `a` to `b`.
///
/// # Safety
///
/// `peer` is open; `a` and `b` hold its joints.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn covplan_peer_distance(
    peer: *const Peer,
    a: *const f64,
    b: *const f64,
) -> f64 {
    // SAFETY: as the caller promises.
    let peer = unsafe { &*peer };
    let n = peer.model.joints();
    // SAFETY: as the caller promises.
    let (a, b) = unsafe { (angles(a, n), angles(b, n)) };
    guarded(f64::NAN, || peer.model.distance(a, b))
}

/// The configurations within the limits whose end effector is at the goal pose and whose first
/// `joints − 3` angles are `free`: writes up to two into `out` and returns how many.
///
/// # Safety
///
/// `peer` is open; `free` holds `joints − 3` values (none for 3 joints: may be null then);
/// `out` has room for `2 × joints`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn covplan_peer_goal_configurations(
    peer: *const Peer,
    free: *const f64,
    out: *mut f64,
) -> usize {
    // SAFETY: as the caller promises.
    let peer = unsafe { &*peer };
    let n = peer.model.joints();
    let free: &[f64] = if n == 3 {
        &[]
    } else {
        // SAFETY: as the caller promises.
        unsafe { angles(free, n - 3) }
    };
    // SAFETY: as the caller promises.
    let out = unsafe { std::slice::from_raw_parts_mut(out, 2 * n) };
    guarded(0, || peer.model.goal_configurations(free, out))
}

/// A certified lower bound on the Σ-length of any motion from `q` to the goal pose (covplan's
/// task-space bound `c·|x(q) − x_goal|_W`).
///
/// # Safety
///
/// `peer` is open; `q` holds its joints.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn covplan_peer_goal_bound(peer: *const Peer, q: *const f64) -> f64 {
    // SAFETY: as the caller promises.
    let peer = unsafe { &*peer };
    // SAFETY: as the caller promises.
    let q = unsafe { angles(q, peer.model.joints()) };
    guarded(0.0, || peer.model.goal_bound(q))
}

/// Nonzero when the end effector at `q` is at the goal pose, within the tolerance that
/// `covplan_peer_path_length` checks a path's end with.
///
/// # Safety
///
/// `peer` is open; `q` holds its joints.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn covplan_peer_at_goal(peer: *const Peer, q: *const f64) -> c_int {
    // SAFETY: as the caller promises.
    let peer = unsafe { &*peer };
    // SAFETY: as the caller promises.
    let q = unsafe { angles(q, peer.model.joints()) };
    guarded(0, || {
        c_int::from(peer.model.goal_error(q) <= GOAL_TOLERANCE)
    })
}

/// The least Σ-length of any joint motion from the start to the goal pose, obstacles ignored
/// (NaN when no configuration within the limits reaches it).
///
/// # Safety
///
/// `peer` is open.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn covplan_peer_least_motion(peer: *const Peer) -> f64 {
    // SAFETY: as the caller promises.
    unsafe { &*peer }.least.unwrap_or(f64::NAN)
}

/// Resets the collision counters that the next record reports.
///
/// # Safety
///
/// `peer` is open.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn covplan_peer_reset_counters(peer: *const Peer) {
    // SAFETY: as the caller promises.
    let counters = &unsafe { &*peer }.counters;
    for counter in [&counters.checks, &counters.motions, &counters.nanos] {
        counter.store(0, Ordering::Relaxed);
    }
}

/// Checks a path by covplan's rules and returns its Σ-length; NaN, with the reason in `error`,
/// when it does not start at the start, leaves the limits, collides or does not end at the goal
/// pose. The check does not count in the collision counters.
///
/// # Safety
///
/// `peer` is open; `states` holds `count × joints` values; `error` is null or has room for
/// `error_len` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn covplan_peer_path_length(
    peer: *const Peer,
    states: *const f64,
    count: usize,
    error: *mut c_char,
    error_len: usize,
) -> f64 {
    // SAFETY: as the caller promises.
    let peer = unsafe { &*peer };
    let n = peer.model.joints();
    let states: &[f64] = if count == 0 || states.is_null() {
        &[]
    } else {
        // SAFETY: as the caller promises.
        unsafe { std::slice::from_raw_parts(states, count * n) }
    };
    let checked = catch_unwind(AssertUnwindSafe(|| {
        path_length(peer.model.as_ref(), states)
    }))
    .unwrap_or_else(|_| Err("covplan panicked checking the path".into()));
    match checked {
        Ok(length) => length,
        Err(message) => {
            // SAFETY: as the caller promises.
            unsafe { report(error, error_len, &message) };
            f64::NAN
        }
    }
}

fn path_length(model: &dyn Model, states: &[f64]) -> Result<f64, String> {
    let n = model.joints();
    let unused = Counters::default();
    let mut start = vec![0.0; n];
    model.start(&mut start);
    let configurations: Vec<&[f64]> = states.chunks_exact(n).collect();
    let (Some(first), Some(last)) = (configurations.first(), configurations.last()) else {
        return Err("the path is empty".into());
    };
    if model.distance(first, &start) > GOAL_TOLERANCE {
        return Err(format!(
            "the path starts at {first:?}, not at the start {start:?}"
        ));
    }
    if !model.state_free(first, &unused) {
        return Err("the start is not free".into());
    }
    let mut length = 0.0;
    for (k, pair) in configurations.windows(2).enumerate() {
        if !model.motion_free(pair[0], pair[1], &unused) {
            return Err(format!(
                "motion {k} of the path collides or leaves the limits"
            ));
        }
        length += model.distance(pair[0], pair[1]);
    }
    let error = model.goal_error(last);
    if error.is_nan() || error > GOAL_TOLERANCE {
        return Err(format!("the path ends {error:e} from the goal pose"));
    }
    Ok(length)
}

/// Appends `record` to the JSON-lines file `file` as covplan's sweep record of this problem,
/// with the collision counters since the last reset and the bound. Returns 0, or −1 with the
/// reason in `error`.
///
/// # Safety
///
/// `peer` is open; `file` and the record's strings are NUL-terminated (its `error` may be
/// null); `error` is null or has room for `error_len` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn covplan_peer_write_record(
    peer: *const Peer,
    file: *const c_char,
    record: *const PeerRecord,
    error: *mut c_char,
    error_len: usize,
) -> c_int {
    // SAFETY: as the caller promises.
    let (peer, run, file) = unsafe { (&*peer, &*record, CStr::from_ptr(file)) };
    let text = |s: *const c_char| {
        // SAFETY: as the caller promises.
        (!s.is_null()).then(|| unsafe { CStr::from_ptr(s) }.to_string_lossy().into_owned())
    };
    let finite = |x: f64| x.is_finite().then_some(x);
    let solved = run.solved != 0;
    let failure = text(run.error);
    let evaluating =
        std::time::Duration::from_nanos(peer.counters.nanos.load(Ordering::Relaxed)).as_secs_f64();
    let evaluating = evaluating.min(run.time_total);
    let planner = text(run.planner).unwrap_or_default();
    let record = Record {
        job: usize::try_from(run.job).unwrap_or(usize::MAX),
        // The budget, which the planner's name ends with (`ompl:RRTstar@0.1s`).
        time_limit: planner
            .rsplit_once('@')
            .and_then(|(_, budget)| budget.strip_suffix('s')?.parse().ok()),
        planner,
        lookahead: None,
        problem: peer.problem.to_string_lossy().into_owned(),
        digest: None,
        seed: run.seed,
        run: run.run,
        status: match (&failure, solved) {
            (Some(_), _) => "error",
            (None, true) => "solved",
            (None, false) => "time_limit",
        }
        .into(),
        solved,
        cost: finite(run.cost).filter(|_| solved),
        path_edges: solved.then_some(run.path_edges),
        optimal: false,
        time_total: run.time_total,
        time_first_solution: finite(run.time_first_solution),
        // A sampling planner proves no bound on its cost, and its anytime curve is in OMPL's own
        // log, not here.
        bound: None,
        anytime: Vec::new(),
        time_evaluating: evaluating,
        time_searching: run.time_total - evaluating,
        expansions: run.vertices,
        edge_evaluations: peer.counters.motions.load(Ordering::Relaxed),
        collision_checks: peer.counters.checks.load(Ordering::Relaxed),
        cache_hits: 0,
        rewires: 0,
        reexpansions: 0,
        executed_sigma_length: finite(run.executed).filter(|_| solved),
        least_sigma_length: peer.least.filter(|_| solved),
        peak_memory_bytes: None,
        error: failure,
        machine: machine(),
        version: text(run.version).unwrap_or_default(),
    };
    let path = file.to_string_lossy().into_owned();
    let written = catch_unwind(AssertUnwindSafe(|| -> Result<(), String> {
        let mut line = serde_json::to_vec(&record).map_err(|e| e.to_string())?;
        line.push(b'\n');
        std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .and_then(|mut out| out.write_all(&line))
            .map_err(|e| format!("cannot write {path}: {e}"))
    }));
    match written {
        Ok(Ok(())) => 0,
        Ok(Err(message)) => {
            // SAFETY: as the caller promises.
            unsafe { report(error, error_len, &message) };
            -1
        }
        Err(_) => {
            // SAFETY: as the caller promises.
            unsafe { report(error, error_len, "covplan panicked writing the record") };
            -1
        }
    }
}
