//! Integration tests of `covplan::kinematics` and the task-space tensors of `covplan::metric`.
//!
//! Every expected value comes from an independent route:
//! - golden vectors computed outside Rust (`tests/fixtures/planar_vectors.json`);
//! - central finite differences of forward kinematics for the Jacobians;
//! - textbook identities (frame change, square-Jacobian inverse, determinant of a 2-link arm,
//!   `M ⪰ M*`, isotropic covariance) for the tensors;
//! - the annulus formula and closed-form elbow solutions derived here, by another triangle than
//!   the crate's, for reachability and inverse kinematics;
//! - nalgebra's SVD and eigen-solvers for singular values and definiteness.
//!
//! Random inputs come from a seeded generator, so every run checks the same cases.

#![cfg(feature = "arm")]

use std::f64::consts::PI;

use covplan::kinematics::{
    Covariance, CovarianceError, IkSettings, Jacobian, JointLimits, Joints, KinematicsError,
    PlanarArm, Pose, Unusable, smallest_singular_value, wrap_angle, wrap_joints,
};
use covplan::metric::{inverse_pullback, pushforward, submersion, tensor_length};
use nalgebra::{DMatrix, Matrix2, Matrix3, SMatrix, Vector3};

use json::Value;

/// Agreement asked of the golden vectors, of tensor identities and of inverse kinematics.
const TOL: f64 = 1e-9;
/// Step of the central finite differences.
const FD_STEP: f64 = 1e-6;
/// Agreement asked of the finite differences: their truncation error is `O(h²) ≈ 1e-12`, their
/// rounding error about `ε·reach / h ≈ 1e-9`.
const FD_TOL: f64 = 1e-8;
/// Below this `σ_min(J)` the tensors grow like `1/σ_min²` and a relative 1e-9 means nothing, so
/// the identity tests skip such configurations.
const WELL_CONDITIONED: f64 = 0.05;
/// Random configurations (or poses) per property.
const SAMPLES: usize = 200;

// ---------------------------------------------------------------------------------------------
// Helpers: random inputs, comparisons, independent formulas
// ---------------------------------------------------------------------------------------------

/// A seeded `SplitMix64` generator: reproducible random inputs without a dependency.
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Self {
        Self(seed)
    }

    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[low, high)`.
    fn uniform(&mut self, low: f64, high: f64) -> f64 {
        let unit = (self.next_u64() >> 11) as f64 / (1_u64 << 53) as f64;
        low + (high - low) * unit
    }

    fn joints<const N: usize>(&mut self, low: f64, high: f64) -> Joints<N> {
        Joints::from_fn(|_, _| self.uniform(low, high))
    }

    /// An arm with links between 0.3 and 1.5 long.
    fn arm<const N: usize>(&mut self) -> PlanarArm<N> {
        PlanarArm::new(std::array::from_fn(|_| self.uniform(0.3, 1.5))).expect("positive lengths")
    }

    /// A random correlated covariance `A Aᵀ + 0.1 I`: symmetric and positive definite.
    fn covariance<const N: usize>(&mut self) -> Covariance<N> {
        let a = SMatrix::<f64, N, N>::from_fn(|_, _| self.uniform(-1.0, 1.0));
        Covariance::new(a * a.transpose() + SMatrix::<f64, N, N>::identity() * 0.1)
            .expect("A Aᵀ + 0.1 I is positive definite")
    }

    /// A task-space increment `(Δx, Δy, Δφ)`.
    fn increment(&mut self) -> [f64; 3] {
        std::array::from_fn(|_| self.uniform(-1.0, 1.0))
    }

    /// A pose in the square of side `2·half_side` around the base, any heading.
    fn pose(&mut self, half_side: f64) -> Pose {
        Pose::new(
            self.uniform(-half_side, half_side),
            self.uniform(-half_side, half_side),
            self.uniform(-PI, PI),
        )
    }
}

/// `|actual − expected| ≤ tol · max(1, |expected|)`: absolute near zero, relative when large.
fn near(actual: f64, expected: f64, tol: f64) -> bool {
    (actual - expected).abs() <= tol * expected.abs().max(1.0)
}

fn assert_near(actual: f64, expected: f64, tol: f64, what: &str) {
    assert!(
        near(actual, expected, tol),
        "{what}: got {actual:e}, expected {expected:e} (difference {:e})",
        actual - expected
    );
}

/// Entry-wise agreement, relative to the largest entry of `expected` (a tensor near a singularity
/// has entries of very different sizes; the small ones carry the big ones' rounding).
fn assert_matrices_near<const R: usize, const C: usize>(
    actual: &SMatrix<f64, R, C>,
    expected: &SMatrix<f64, R, C>,
    tol: f64,
    what: &str,
) {
    let scale = expected.amax().max(1.0);
    let difference = (actual - expected).amax();
    assert!(
        difference <= tol * scale,
        "{what}: largest difference {difference:e} (scale {scale:e})\ngot {actual}expected {expected}"
    );
}

/// Whether `angle` lies in (−π, π], the range of wrapped angles.
fn is_wrapped(angle: f64) -> bool {
    angle > -PI && angle <= PI
}

/// The configuration `q` reaches `target` (position and wrapped heading to [`TOL`]) and its
/// angles are wrapped.
fn assert_reaches<const N: usize>(arm: &PlanarArm<N>, q: &Joints<N>, target: &Pose, what: &str) {
    let reached = arm.pose(q);
    let position_error = (reached.x - target.x).hypot(reached.y - target.y);
    let heading_error = wrap_angle(reached.phi - target.phi).abs();
    assert!(
        position_error <= TOL && heading_error <= TOL,
        "{what}: q = {q:?} reaches {reached:?}, not {target:?}"
    );
    assert!(
        q.iter().copied().all(is_wrapped),
        "{what}: q = {q:?} has an angle outside (−π, π]"
    );
}

/// `blockdiag(R(φ)ᵀ, 1)`: takes a world-frame increment `(Δx, Δy, Δφ)` to the end effector's axes.
fn world_to_body(phi: f64) -> Matrix3<f64> {
    let (sin, cos) = phi.sin_cos();
    Matrix3::new(cos, sin, 0.0, -sin, cos, 0.0, 0.0, 0.0, 1.0)
}

/// Takes the end effector's velocity `(ẋ, ẏ, φ̇)` to the spatial twist, the velocity of the body
/// point at the world origin: `v_s = ṗ − ω × p`.
fn world_to_spatial(pose: &Pose) -> Matrix3<f64> {
    Matrix3::new(1.0, 0.0, pose.y, 0.0, 1.0, -pose.x, 0.0, 0.0, 1.0)
}

/// `∂(x, y, φ)/∂q` by central differences of forward kinematics, the heading difference wrapped.
fn world_jacobian_by_differences<const N: usize>(arm: &PlanarArm<N>, q: &Joints<N>) -> Jacobian<N> {
    let mut jacobian = Jacobian::<N>::zeros();
    for joint in 0..N {
        let (mut plus, mut minus) = (*q, *q);
        plus[joint] += FD_STEP;
        minus[joint] -= FD_STEP;
        let (ahead, behind) = (arm.pose(&plus), arm.pose(&minus));
        let column = Vector3::new(
            ahead.x - behind.x,
            ahead.y - behind.y,
            wrap_angle(ahead.phi - behind.phi),
        ) / (2.0 * FD_STEP);
        jacobian.set_column(joint, &column);
    }
    jacobian
}

/// The smallest singular value by nalgebra's SVD (an oracle for the crate's closed form).
fn smallest_singular_value_by_svd<const N: usize>(jacobian: &Jacobian<N>) -> f64 {
    DMatrix::from_iterator(3, N, jacobian.iter().copied())
        .singular_values()
        .min()
}

/// The annulus `[max(0, 2·longest − sum), sum]` of the wrist, links `1..N−1`.
fn wrist_annulus(links: &[f64]) -> (f64, f64) {
    let inner = &links[..links.len() - 1];
    let sum: f64 = inner.iter().sum();
    let longest = inner.iter().copied().fold(0.0, f64::max);
    ((2.0 * longest - sum).max(0.0), sum)
}

/// Distance from the base of the wrist point: the pose minus the last link.
fn wrist_distance(links: &[f64], pose: &Pose) -> f64 {
    let last = links[links.len() - 1];
    (pose.x - last * pose.phi.cos()).hypot(pose.y - last * pose.phi.sin())
}

/// How far inside the wrist annulus the pose is (negative outside).
fn annulus_margin(links: &[f64], pose: &Pose) -> f64 {
    let (min, max) = wrist_annulus(links);
    let distance = wrist_distance(links, pose);
    (distance - min).min(max - distance)
}

/// Both closed-form configurations of a 3-link arm at `pose`, from the triangle base–elbow–wrist
/// with the law of cosines at the base (the crate uses the angle at the elbow).
fn elbow_solutions_by_triangle(links: [f64; 3], pose: &Pose) -> [Joints<3>; 2] {
    let [l1, l2, l3] = links;
    let (wx, wy) = (pose.x - l3 * pose.phi.cos(), pose.y - l3 * pose.phi.sin());
    let distance = wx.hypot(wy);
    let towards_wrist = wy.atan2(wx);
    let base_angle = ((distance * distance + l1 * l1 - l2 * l2) / (2.0 * l1 * distance))
        .clamp(-1.0, 1.0)
        .acos();
    [towards_wrist - base_angle, towards_wrist + base_angle].map(|first| {
        let (elbow_x, elbow_y) = (l1 * first.cos(), l1 * first.sin());
        let second = (wy - elbow_y).atan2(wx - elbow_x);
        Joints::from([
            wrap_angle(first),
            wrap_angle(second - first),
            wrap_angle(pose.phi - second),
        ])
    })
}

/// The largest wrapped difference between two configurations.
fn joint_distance<const N: usize>(a: &Joints<N>, b: &Joints<N>) -> f64 {
    wrap_joints(&(a - b)).amax()
}

/// A random configuration whose Jacobian is well conditioned, and its pose.
fn well_conditioned_target<const N: usize>(
    arm: &PlanarArm<N>,
    rng: &mut Rng,
    sigma_min: f64,
) -> (Joints<N>, Pose) {
    loop {
        let q = rng.joints::<N>(-PI, PI);
        if smallest_singular_value(&arm.jacobian(&q)) >= sigma_min {
            return (q, arm.pose(&q));
        }
    }
}

// ---------------------------------------------------------------------------------------------
// 1. Golden vectors
// ---------------------------------------------------------------------------------------------

/// `[f64; K]` from a JSON array of numbers.
fn array<const K: usize>(value: &Value) -> [f64; K] {
    let numbers = value.numbers();
    numbers
        .try_into()
        .unwrap_or_else(|numbers: Vec<f64>| panic!("expected {K} numbers, got {}", numbers.len()))
}

/// An `R × C` matrix from a JSON array of `R` rows of `C` numbers.
fn matrix<const R: usize, const C: usize>(value: &Value) -> SMatrix<f64, R, C> {
    let rows: Vec<[f64; C]> = value.as_array().iter().map(array::<C>).collect();
    assert_eq!(rows.len(), R, "expected {R} rows");
    SMatrix::from_fn(|row, column| rows[row][column])
}

fn check_case<const N: usize>(case: &Value, name: &str) {
    let arm = PlanarArm::new(array::<N>(case.get("L"))).expect("fixture arm");
    let q = Joints::from(array::<N>(case.get("q")));
    let sigma = Covariance::new(matrix::<N, N>(case.get("Sigma"))).expect("fixture Σ");

    let pose = arm.pose(&q);
    let fk = array::<3>(case.get("fk"));
    assert_near(pose.x, fk[0], TOL, &format!("{name}: x"));
    assert_near(pose.y, fk[1], TOL, &format!("{name}: y"));
    assert!(
        is_wrapped(pose.phi),
        "{name}: heading {} not wrapped",
        pose.phi
    );
    assert_near(
        wrap_angle(pose.phi - fk[2]),
        0.0,
        TOL,
        &format!("{name}: φ"),
    );

    let world = arm.jacobian(&q);
    let expected_world = matrix::<3, N>(case.get("J_world"));
    assert_matrices_near(&world, &expected_world, TOL, &format!("{name}: J_world"));
    let body = matrix::<3, N>(case.get("J_body"));
    assert_matrices_near(
        &arm.body_jacobian(&q),
        &body,
        TOL,
        &format!("{name}: J_body"),
    );
    let spatial = matrix::<3, N>(case.get("J_spatial"));
    let what = format!("{name}: J_spatial");
    assert_matrices_near(&arm.spatial_jacobian(&q), &spatial, TOL, &what);

    // The fused pass must agree with the separate ones.
    let (fused_pose, fused_jacobian) = arm.pose_and_jacobian(&q);
    assert_matrices_near(&fused_jacobian, &world, 0.0, &format!("{name}: fused J"));
    assert_near(fused_pose.x, pose.x, 1e-15, &format!("{name}: fused x"));
    assert_near(fused_pose.y, pose.y, 1e-15, &format!("{name}: fused y"));
    assert_near(fused_pose.phi, pose.phi, 1e-15, &format!("{name}: fused φ"));

    let m = inverse_pullback(&world, &sigma).expect("full-rank fixture Jacobian");
    assert_matrices_near(
        &m,
        &matrix::<3, 3>(case.get("M")),
        TOL,
        &format!("{name}: M"),
    );
    let m_star = submersion(&world, &sigma).expect("full-rank fixture Jacobian");
    let expected_m_star = matrix::<3, 3>(case.get("M_star"));
    assert_matrices_near(&m_star, &expected_m_star, TOL, &format!("{name}: M*"));
    let expected_push = matrix::<3, 3>(case.get("pushforward"));
    let what = format!("{name}: JΣJᵀ");
    assert_matrices_near(&pushforward(&world, &sigma), &expected_push, TOL, &what);

    let dx = array::<3>(case.get("dx_world"));
    let length = tensor_length(&m, &dx);
    let what = format!("{name}: covariant length");
    assert_near(length, case.get("covariant_len").as_f64(), TOL, &what);

    let manipulability = (world * world.transpose()).determinant().sqrt();
    let what = format!("{name}: manipulability");
    assert_near(
        manipulability,
        case.get("manipulability").as_f64(),
        TOL,
        &what,
    );
}

#[test]
fn golden_vectors_match_kinematics_jacobians_and_tensors() {
    let fixture = Value::parse(include_str!("fixtures/planar_vectors.json"));
    let cases = fixture.get("cases").as_array();
    assert_eq!(cases.len(), 12, "the fixture has 12 cases");
    for (index, case) in cases.iter().enumerate() {
        let name = format!("case {index} ({})", case.get("arm").as_str());
        match case.get("L").as_array().len() {
            3 => check_case::<3>(case, &name),
            4 => check_case::<4>(case, &name),
            links => panic!("{name}: no test instance for {links} links"),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// 2. Jacobians against finite differences
// ---------------------------------------------------------------------------------------------

fn check_jacobians_by_differences<const N: usize>(seed: u64) {
    let mut rng = Rng::new(seed);
    for _ in 0..SAMPLES {
        let arm = rng.arm::<N>();
        // Angles beyond ±π too, so that the heading wraps inside the differences.
        let q = rng.joints::<N>(-2.0 * PI, 2.0 * PI);
        let pose = arm.pose(&q);
        let world = world_jacobian_by_differences(&arm, &q);
        let what = format!("{N} links, q = {q:?}");
        assert_matrices_near(
            &arm.jacobian(&q),
            &world,
            FD_TOL,
            &format!("J_world, {what}"),
        );
        let body = world_to_body(pose.phi) * world;
        assert_matrices_near(
            &arm.body_jacobian(&q),
            &body,
            FD_TOL,
            &format!("J_body, {what}"),
        );
        let spatial = world_to_spatial(&pose) * world;
        let jacobian = arm.spatial_jacobian(&q);
        assert_matrices_near(&jacobian, &spatial, FD_TOL, &format!("J_spatial, {what}"));

        // The joint positions run from the base to the end effector.
        let points = arm.joint_positions(&q);
        assert_eq!(points.len(), N + 1, "{what}");
        let base = points[0];
        assert!(
            base[0].abs() + base[1].abs() == 0.0,
            "{what}: base at {base:?}"
        );
        assert_near(
            points[N][0],
            pose.x,
            1e-12,
            &format!("last joint x, {what}"),
        );
        assert_near(
            points[N][1],
            pose.y,
            1e-12,
            &format!("last joint y, {what}"),
        );
    }
}

#[test]
fn jacobians_match_finite_differences_of_forward_kinematics() {
    check_jacobians_by_differences::<2>(21);
    check_jacobians_by_differences::<3>(22);
    check_jacobians_by_differences::<4>(23);
    check_jacobians_by_differences::<7>(24);
}

// ---------------------------------------------------------------------------------------------
// 3. Frame invariance of the tensor lengths
// ---------------------------------------------------------------------------------------------

type TensorFn<const N: usize> = fn(&Jacobian<N>, &Covariance<N>) -> Option<Matrix3<f64>>;

fn check_frame_invariance<const N: usize>(seed: u64) {
    let mut rng = Rng::new(seed);
    let tensors: [(&str, TensorFn<N>); 2] = [("M", inverse_pullback), ("M*", submersion)];
    let mut checked = 0;
    for _ in 0..SAMPLES {
        let (arm, sigma, q) = (
            rng.arm::<N>(),
            rng.covariance::<N>(),
            rng.joints::<N>(-PI, PI),
        );
        let world = arm.jacobian(&q);
        if smallest_singular_value(&world) < WELL_CONDITIONED {
            continue;
        }
        let body = arm.body_jacobian(&q);
        let d_world = rng.increment();
        let d_body = world_to_body(arm.pose(&q).phi) * Vector3::from(d_world);
        let d_body = [d_body.x, d_body.y, d_body.z];
        for (name, tensor) in tensors {
            let in_world = tensor_length(&tensor(&world, &sigma).expect("full rank"), &d_world);
            let in_body = tensor_length(&tensor(&body, &sigma).expect("full rank"), &d_body);
            let what = format!("{name}, {N} links, q = {q:?}, d = {d_world:?}");
            assert!(
                (in_body - in_world).abs() <= TOL * in_world,
                "{what}: body length {in_body:e} ≠ world length {in_world:e}"
            );
        }
        checked += 1;
    }
    assert!(
        checked > SAMPLES / 2,
        "only {checked} well-conditioned samples"
    );
}

#[test]
fn body_and_world_tensors_give_the_same_lengths() {
    check_frame_invariance::<3>(31);
    check_frame_invariance::<4>(32);
    check_frame_invariance::<7>(33);
}

// ---------------------------------------------------------------------------------------------
// 4. Square Jacobians (3 links) and determinant oracles
// ---------------------------------------------------------------------------------------------

#[test]
fn three_link_tensors_are_the_inverse_jacobian_sandwich() {
    let mut rng = Rng::new(41);
    let mut checked = 0;
    for _ in 0..SAMPLES {
        let (arm, sigma, q) = (
            rng.arm::<3>(),
            rng.covariance::<3>(),
            rng.joints::<3>(-PI, PI),
        );
        let jacobian = arm.jacobian(&q);
        if smallest_singular_value(&jacobian) < WELL_CONDITIONED {
            continue;
        }
        let inverse = jacobian
            .try_inverse()
            .expect("well-conditioned square Jacobian");
        let expected = inverse.transpose() * sigma.matrix() * inverse;
        let m = inverse_pullback(&jacobian, &sigma).expect("full rank");
        let m_star = submersion(&jacobian, &sigma).expect("full rank");
        assert_matrices_near(&m, &expected, TOL, &format!("M = J⁻ᵀΣJ⁻¹ at q = {q:?}"));
        assert_matrices_near(&m_star, &m, TOL, &format!("M* = M at q = {q:?}"));
        checked += 1;
    }
    assert!(
        checked > SAMPLES / 2,
        "only {checked} well-conditioned samples"
    );
}

#[test]
fn jacobian_determinants_follow_the_elbow_sine() {
    let mut rng = Rng::new(42);
    for _ in 0..SAMPLES {
        // 3 links: subtracting the last column from the others leaves the 2-link cross product
        // of links 1 and 2, `l1 l2 sin q2`, whatever the last link.
        let arm = rng.arm::<3>();
        let q = rng.joints::<3>(-PI, PI);
        let [l1, l2, _] = *arm.links();
        let expected = l1 * l2 * q[1].sin();
        let what = format!("det J_w, 3 links, q = {q:?}");
        assert_near(arm.jacobian(&q).determinant(), expected, 1e-12, &what);

        // 2 links: the position rows form the classic square Jacobian, determinant `l1 l2 sin q2`.
        let arm = rng.arm::<2>();
        let q = rng.joints::<2>(-PI, PI);
        let [l1, l2] = *arm.links();
        let position_rows: Matrix2<f64> = arm.jacobian(&q).fixed_rows::<2>(0).into_owned();
        let what = format!("det of position rows, 2 links, q = {q:?}");
        assert_near(
            position_rows.determinant(),
            l1 * l2 * q[1].sin(),
            1e-12,
            &what,
        );
    }
}

// ---------------------------------------------------------------------------------------------
// 5. M ⪰ M*, and the isotropic covariance
// ---------------------------------------------------------------------------------------------

#[test]
fn inverse_pullback_dominates_submersion_for_four_links() {
    let mut rng = Rng::new(51);
    let mut checked = 0;
    for _ in 0..SAMPLES {
        let (arm, sigma, q) = (
            rng.arm::<4>(),
            rng.covariance::<4>(),
            rng.joints::<4>(-PI, PI),
        );
        let jacobian = arm.jacobian(&q);
        if smallest_singular_value(&jacobian) < WELL_CONDITIONED {
            continue;
        }
        let m = inverse_pullback(&jacobian, &sigma).expect("full rank");
        let m_star = submersion(&jacobian, &sigma).expect("full rank");
        // M* is the least Σ-cost of any joint motion, M that of one particular motion (J⁺dx).
        let smallest = (m - m_star).symmetric_eigenvalues().min();
        assert!(
            smallest >= -TOL * m.amax().max(1.0),
            "M − M* has eigenvalue {smallest:e} at q = {q:?}\nM = {m}M* = {m_star}"
        );
        checked += 1;
    }
    assert!(
        checked > SAMPLES / 2,
        "only {checked} well-conditioned samples"
    );
}

fn check_isotropic_covariance<const N: usize>(seed: u64) {
    let mut rng = Rng::new(seed);
    for _ in 0..SAMPLES {
        let (arm, q) = (rng.arm::<N>(), rng.joints::<N>(-PI, PI));
        let jacobian = arm.jacobian(&q);
        if smallest_singular_value(&jacobian) < WELL_CONDITIONED {
            continue;
        }
        let scale = rng.uniform(0.01, 10.0);
        let sigma = Covariance::<N>::diagonal([scale; N]).expect("positive variance");
        let expected = (jacobian * jacobian.transpose())
            .try_inverse()
            .expect("full rank")
            * scale;
        let what = format!("Σ = {scale}·I, {N} links, q = {q:?}");
        let m = inverse_pullback(&jacobian, &sigma).expect("full rank");
        assert_matrices_near(&m, &expected, TOL, &format!("M, {what}"));
        let m_star = submersion(&jacobian, &sigma).expect("full rank");
        assert_matrices_near(&m_star, &expected, TOL, &format!("M*, {what}"));
    }
}

#[test]
fn isotropic_covariance_gives_the_scaled_inverse_gram_matrix() {
    check_isotropic_covariance::<3>(52);
    check_isotropic_covariance::<4>(53);
    check_isotropic_covariance::<7>(54);
}

// ---------------------------------------------------------------------------------------------
// 6. Reachability
// ---------------------------------------------------------------------------------------------

/// Checks `is_reachable` against the annulus formula on random poses around the base; returns how
/// many were reachable and how many not.
fn check_reachability_formula<const N: usize>(arm: &PlanarArm<N>, rng: &mut Rng) -> (usize, usize) {
    let links = arm.links();
    let (min, max) = wrist_annulus(links);
    let (mut reachable, mut unreachable) = (0, 0);
    for _ in 0..SAMPLES {
        let pose = rng.pose(arm.reach());
        let distance = wrist_distance(links, &pose);
        // The crate allows a slack of 1e-12·reach at the edges; stay clear of it.
        if (distance - min).abs() < 1e-9 || (distance - max).abs() < 1e-9 {
            continue;
        }
        let expected = distance >= min && distance <= max;
        let what = format!("{links:?}, pose {pose:?}, wrist at {distance}, annulus [{min}, {max}]");
        assert_eq!(arm.is_reachable(&pose), expected, "{what}");
        match arm.reachability(&pose) {
            Ok(()) => reachable += 1,
            Err(Unusable::Unreachable {
                wrist_distance: reported,
                min: reported_min,
                max: reported_max,
            }) => {
                assert_near(
                    reported,
                    distance,
                    1e-12,
                    &format!("wrist distance, {what}"),
                );
                assert_near(reported_min, min, 1e-12, &format!("inner radius, {what}"));
                assert_near(reported_max, max, 1e-12, &format!("outer radius, {what}"));
                unreachable += 1;
            }
            Err(other) => panic!("{what}: unexpected {other:?}"),
        }
    }
    (reachable, unreachable)
}

#[test]
fn reachability_is_the_wrist_annulus() {
    let mut rng = Rng::new(61);
    // Equal links (inner radius 0), unequal ones with a hole (inner radius 1), random ones.
    let fixed = [[1.0; 4], [2.0, 0.5, 0.5, 0.3]];
    for links in fixed {
        let (reachable, unreachable) =
            check_reachability_formula(&PlanarArm::new(links).unwrap(), &mut rng);
        assert!(
            reachable > 0 && unreachable > 0,
            "{links:?}: {reachable}/{unreachable}"
        );
    }
    for _ in 0..20 {
        let arm = rng.arm::<3>();
        let (reachable, unreachable) = check_reachability_formula(&arm, &mut rng);
        assert!(
            reachable > 0 && unreachable > 0,
            "{arm:?}: {reachable}/{unreachable}"
        );
        check_reachability_formula(&rng.arm::<4>(), &mut rng);
        // Two links: the wrist must sit on a circle, so random poses are (almost) never reachable.
        check_reachability_formula(&rng.arm::<2>(), &mut rng);
    }
}

fn check_forward_kinematics_reachable<const N: usize>(seed: u64) {
    let mut rng = Rng::new(seed);
    for _ in 0..SAMPLES {
        let arm = rng.arm::<N>();
        // Random configurations, and the edges of the annulus: stretched straight, and folded
        // back at every joint but the last.
        let folded = Joints::<N>::from_fn(|joint, _| {
            if joint == 0 || joint == N - 1 {
                0.3
            } else {
                PI
            }
        });
        for q in [rng.joints::<N>(-PI, PI), Joints::zeros(), folded] {
            let pose = arm.pose(&q);
            assert!(
                arm.is_reachable(&pose),
                "{:?}: pose {pose:?} of q = {q:?} is not reachable: {:?}",
                arm.links(),
                arm.reachability(&pose)
            );
        }
    }
}

#[test]
fn poses_from_forward_kinematics_are_reachable() {
    check_forward_kinematics_reachable::<2>(62);
    check_forward_kinematics_reachable::<3>(63);
    check_forward_kinematics_reachable::<4>(64);
    check_forward_kinematics_reachable::<7>(65);
}

// ---------------------------------------------------------------------------------------------
// 7. Inverse kinematics on unreachable poses
// ---------------------------------------------------------------------------------------------

fn check_ik_refuses_unreachable<const N: usize>(seed: u64) {
    let mut rng = Rng::new(seed);
    let settings = IkSettings::default();
    let mut checked = 0;
    for _ in 0..SAMPLES {
        let arm = rng.arm::<N>();
        // A box larger than the workspace, so that poses beyond the reach are common too.
        let pose = rng.pose(1.5 * arm.reach());
        if annulus_margin(arm.links(), &pose) > -1e-6 {
            continue;
        }
        let (seed, reference) = (rng.joints::<N>(-PI, PI), rng.joints::<N>(-PI, PI));
        let sigma = rng.covariance::<N>();
        let what = format!("{:?}, pose {pose:?}", arm.links());
        let seeded = arm.solve_seeded(&pose, &seed, &settings);
        assert!(
            matches!(seeded, Err(Unusable::Unreachable { .. })),
            "seeded, {what}: {seeded:?}"
        );
        let canonical = arm.solve_canonical(&pose, &reference, &sigma, &settings);
        let message = format!("canonical, {what}: {canonical:?}");
        assert!(
            matches!(canonical, Err(Unusable::Unreachable { .. })),
            "{message}"
        );
        checked += 1;
    }
    assert!(checked > SAMPLES / 4, "only {checked} unreachable samples");
}

#[test]
fn inverse_kinematics_never_solves_an_unreachable_pose() {
    check_ik_refuses_unreachable::<3>(71);
    check_ik_refuses_unreachable::<4>(72);
}

// ---------------------------------------------------------------------------------------------
// 8. Inverse kinematics on reachable poses
// ---------------------------------------------------------------------------------------------

fn check_seeded_from_nearby<const N: usize>(seed: u64) {
    let mut rng = Rng::new(seed);
    let settings = IkSettings::default();
    for _ in 0..SAMPLES {
        let arm = rng.arm::<N>();
        let (truth, pose) = well_conditioned_target(&arm, &mut rng, 0.1);
        let start = truth + rng.joints::<N>(-0.1, 0.1);
        let what = format!("{N} links {:?}, seed {start:?}, pose {pose:?}", arm.links());
        let q = arm
            .solve_seeded(&pose, &start, &settings)
            .unwrap_or_else(|error| panic!("{what}: {error}"));
        assert_reaches(&arm, &q, &pose, &what);
        if N == 3 {
            // Three links have no self-motion: a nearby seed finds the configuration itself.
            let distance = joint_distance(&q, &truth);
            assert!(
                distance < 1e-8,
                "{what}: {q:?} is {distance} from {truth:?}"
            );
        }
    }
}

#[test]
fn seeded_inverse_kinematics_converges_from_a_nearby_seed() {
    check_seeded_from_nearby::<3>(81);
    check_seeded_from_nearby::<4>(82);
    check_seeded_from_nearby::<7>(83);
}

fn check_canonical_reaches<const N: usize>(
    arm: &PlanarArm<N>,
    reference: &Joints<N>,
    sigma: &Covariance<N>,
    seed: u64,
) {
    let mut rng = Rng::new(seed);
    let settings = IkSettings::default();
    for _ in 0..SAMPLES {
        let (_, pose) = well_conditioned_target(arm, &mut rng, 0.1);
        let what = format!("{N} links {:?}, pose {pose:?}", arm.links());
        let q = arm
            .solve_canonical(&pose, reference, sigma, &settings)
            .unwrap_or_else(|error| panic!("{what}: {error}"));
        assert_reaches(arm, &q, &pose, &what);
    }
}

#[test]
fn canonical_inverse_kinematics_reaches_the_pose() {
    let reference = Joints::from([0.3, 0.6, 0.6, 0.6]);
    for links in [[1.0; 4], [1.5, 1.0, 0.75, 0.5]] {
        let arm = PlanarArm::new(links).unwrap();
        let sigma = Covariance::from_std_devs([1.0, 0.75, 0.5, 0.25]).unwrap();
        check_canonical_reaches(&arm, &reference, &sigma, 84);
        let correlated = Rng::new(85).covariance::<4>();
        check_canonical_reaches(&arm, &reference, &correlated, 86);
    }
    let arm = PlanarArm::new([1.0, 0.8, 0.6]).unwrap();
    let sigma = Covariance::from_std_devs([1.0, 0.5, 0.25]).unwrap();
    check_canonical_reaches(&arm, &Joints::from([0.3, 0.6, 0.6]), &sigma, 87);
}

/// Canonical solutions of `poses`, as bits.
fn canonical_bits<const N: usize>(
    arm: &PlanarArm<N>,
    poses: &[Pose],
    reference: &Joints<N>,
    sigma: &Covariance<N>,
) -> Vec<Result<[u64; N], Unusable>> {
    let settings = IkSettings::default();
    poses
        .iter()
        .map(|pose| {
            arm.solve_canonical(pose, reference, sigma, &settings)
                .map(|q| std::array::from_fn(|joint| q[joint].to_bits()))
        })
        .collect()
}

fn check_canonical_determinism<const N: usize>(links: [f64; N], reference: Joints<N>, seed: u64) {
    let mut rng = Rng::new(seed);
    let arm = PlanarArm::new(links).unwrap();
    let sigma = rng.covariance::<N>();
    let poses: Vec<Pose> = (0..50)
        .map(|_| well_conditioned_target(&arm, &mut rng, 0.1).1)
        .collect();
    let first = canonical_bits(&arm, &poses, &reference, &sigma);

    // Again in reverse order, after unrelated seeded solves, with a separately built arm: no
    // hidden state may carry over from one call to the next.
    let settings = IkSettings::default();
    for pose in &poses {
        let _ = arm.solve_seeded(pose, &rng.joints::<N>(-PI, PI), &settings);
    }
    let twin = PlanarArm::new(links).unwrap();
    let reversed: Vec<Pose> = poses.iter().rev().copied().collect();
    let mut second = canonical_bits(&twin, &reversed, &reference, &sigma);
    second.reverse();
    assert_eq!(
        first, second,
        "{N} links: canonical IK depends on more than pose and reference"
    );

    // The same pose with its heading given a turn further round: the same configuration.
    let settings = IkSettings::default();
    for pose in &poses {
        let turned = Pose::new(pose.x, pose.y, pose.phi + 2.0 * PI);
        let a = arm.solve_canonical(pose, &reference, &sigma, &settings);
        let b = arm.solve_canonical(&turned, &reference, &sigma, &settings);
        if let (Ok(a), Ok(b)) = (a, b) {
            let distance = joint_distance(&a, &b);
            assert!(
                distance < TOL,
                "{N} links, pose {pose:?}: φ and φ + 2π give {a:?} and {b:?}"
            );
        } else {
            panic!("{N} links, pose {pose:?}: {a:?} / {b:?}");
        }
    }
}

#[test]
fn canonical_inverse_kinematics_is_a_function_of_pose_and_reference() {
    check_canonical_determinism([1.0, 0.8, 0.6], Joints::from([0.3, 0.6, 0.6]), 88);
    check_canonical_determinism(
        [1.5, 1.0, 0.75, 0.5],
        Joints::from([0.3, 0.6, 0.6, 0.6]),
        89,
    );
}

#[test]
fn canonical_three_links_picks_the_elbow_nearer_the_reference() {
    let links = [1.0, 0.8, 0.6];
    let arm = PlanarArm::new(links).unwrap();
    let settings = IkSettings::default();
    let mut rng = Rng::new(810);
    let mut checked = 0;
    for _ in 0..SAMPLES {
        let sigma = rng.covariance::<3>();
        let reference = rng.joints::<3>(-PI, PI);
        let (_, pose) = well_conditioned_target(&arm, &mut rng, 0.0);
        // Near the annulus' edges the two elbows merge and acos loses half the digits.
        if annulus_margin(&links, &pose) < 0.05 {
            continue;
        }
        let solutions = elbow_solutions_by_triangle(links, &pose);
        let [near_cost, far_cost] =
            solutions.map(|q| sigma.norm_squared(&wrap_joints(&(q - reference))));
        if (near_cost - far_cost).abs() < 1e-6 * near_cost.max(far_cost) {
            continue; // a tie: either answer is right
        }
        let expected = if near_cost < far_cost {
            solutions[0]
        } else {
            solutions[1]
        };
        let what = format!("pose {pose:?}, reference {reference:?}, elbows {solutions:?}");
        for solution in &solutions {
            assert_reaches(&arm, solution, &pose, &format!("test oracle, {what}"));
        }
        let q = arm
            .solve_canonical(&pose, &reference, &sigma, &settings)
            .unwrap_or_else(|error| panic!("{what}: {error}"));
        let distance = joint_distance(&q, &expected);
        assert!(distance < TOL, "{what}: got {q:?}, expected {expected:?}");
        assert_reaches(&arm, &q, &pose, &what);
        checked += 1;
    }
    assert!(checked > SAMPLES / 2, "only {checked} samples checked");
}

#[test]
fn canonical_three_links_respects_joint_limits() {
    let links = [1.0, 0.8, 0.6];
    // Only the elbow with `q2 ≥ 0` is allowed.
    let elbow_up = JointLimits::new([-PI, 0.0, -PI], [PI, PI, PI]).unwrap();
    let arm = PlanarArm::new(links).unwrap().with_limits(elbow_up);
    let sigma = Covariance::from_std_devs([1.0, 0.5, 0.25]).unwrap();
    let settings = IkSettings::default();
    let mut rng = Rng::new(811);
    for _ in 0..SAMPLES {
        let (_, pose) = well_conditioned_target(&arm, &mut rng, 0.1);
        // A reference deep in elbow-down territory: the limits must win over nearness.
        let reference = Joints::from([0.0, -2.0, 0.0]);
        let q = arm
            .solve_canonical(&pose, &reference, &sigma, &settings)
            .unwrap_or_else(|error| panic!("pose {pose:?}: {error}"));
        assert!(q[1] >= 0.0, "pose {pose:?}: elbow {q:?} breaks the limits");
        assert_reaches(&arm, &q, &pose, &format!("pose {pose:?}"));
    }
    // A limit that neither elbow meets is reported as such.
    let tight = JointLimits::new([-PI, 2.9, -PI], [PI, PI, PI]).unwrap();
    let arm = PlanarArm::new(links).unwrap().with_limits(tight);
    let pose = arm.pose(&Joints::from([0.2, 1.0, 0.3]));
    let result = arm.solve_canonical(&pose, &Joints::zeros(), &sigma, &settings);
    assert!(
        matches!(result, Err(Unusable::OutsideJointLimits { joint: 1, .. })),
        "{result:?}"
    );
}

#[test]
fn canonical_three_links_wraps_a_folded_elbow() {
    // Folded back (q2 = π) the wrist sits on the inner edge of the annulus; the closed form's
    // elbow is then ±acos(−1) = ±π, and −π is not a wrapped angle.
    let links = [1.0, 0.8, 0.6];
    let arm = PlanarArm::new(links).unwrap();
    let sigma = Covariance::from_std_devs([1.0, 0.5, 0.25]).unwrap();
    let settings = IkSettings::default();
    let mut rng = Rng::new(812);
    for _ in 0..SAMPLES {
        let truth = Joints::from([rng.uniform(-PI, PI), PI, rng.uniform(-PI, PI)]);
        let pose = arm.pose(&truth);
        let reference = rng.joints::<3>(-PI, PI);
        let q = arm
            .solve_canonical(&pose, &reference, &sigma, &settings)
            .unwrap_or_else(|error| panic!("pose {pose:?}: {error}"));
        // Position only to 1e-7: at the fold the closed form loses half the digits.
        let reached = arm.pose(&q);
        let what =
            format!("folded q = {truth:?}, pose {pose:?}, reference {reference:?}: q = {q:?}");
        assert!(
            (reached.x - pose.x).hypot(reached.y - pose.y) < 1e-7,
            "{what}"
        );
        assert!(
            q.iter().copied().all(is_wrapped),
            "{what}: angle outside (−π, π]"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// 9. configure
// ---------------------------------------------------------------------------------------------

#[test]
fn configure_rejects_singular_and_out_of_limit_configurations() {
    let settings = IkSettings::default();
    let arm = PlanarArm::new([1.0, 0.8, 0.6, 0.4]).unwrap();
    let stretched = arm.configure(&Joints::zeros(), &settings);
    match stretched {
        Err(Unusable::IllConditioned {
            sigma_min,
            threshold,
        }) => {
            assert!(sigma_min < 1e-12, "stretched arm has σ_min = {sigma_min}");
            assert_eq!(threshold.to_bits(), settings.min_singular_value.to_bits());
        }
        other => panic!("stretched arm: {other:?}"),
    }

    let limits = JointLimits::symmetric([PI, 1.0, PI, 0.5]).unwrap();
    let limited = arm.with_limits(limits);
    let cases = [
        (Joints::from([0.3, 1.2, 0.4, 0.2]), 1, 1.2),
        (Joints::from([0.3, -1.1, 0.4, 0.2]), 1, -1.1),
        (Joints::from([0.3, 0.4, 0.4, -0.6]), 3, -0.6),
        // Compared after wrapping: 2π + 0.7 is 0.7, beyond joint 3's 0.5.
        (Joints::from([0.3, 0.4, 0.4, 2.0 * PI + 0.7]), 3, 0.7),
    ];
    for (q, expected_joint, expected_angle) in cases {
        let result = limited.configure(&q, &settings);
        let Err(Unusable::OutsideJointLimits {
            joint,
            angle,
            lower,
            upper,
        }) = result
        else {
            panic!("q = {q:?}: {result:?}");
        };
        assert_eq!(joint, expected_joint, "q = {q:?}");
        assert_near(angle, expected_angle, 1e-12, &format!("angle, q = {q:?}"));
        let bound = limits.upper()[joint];
        assert!(lower.to_bits() == (-bound).to_bits() && upper.to_bits() == bound.to_bits());
    }
    // Within limits after wrapping: −2π + 0.4 is 0.4.
    let wrapped = Joints::from([0.3, 0.4 - 2.0 * PI, 0.4, 0.2]);
    assert!(limited.configure(&wrapped, &settings).is_ok());
}

#[test]
fn a_zero_conditioning_threshold_rejects_nothing() {
    // A 2-link arm's JJᵀ is singular everywhere (3 × 2 Jacobian): with a threshold of 0 the
    // rounding of its zero eigenvalue must not decide.
    let arm = PlanarArm::new([1.0, 0.7]).unwrap();
    let mut settings = IkSettings::default();
    settings.min_singular_value = 0.0;
    for i in 0..200 {
        let q = Joints::from([f64::from(i) * 0.031, f64::from(i) * -0.017 + 0.4]);
        assert!(arm.configure(&q, &settings).is_ok(), "q = {q:?}");
    }
}

#[test]
fn configure_accepts_well_conditioned_configurations() {
    let settings = IkSettings::default();
    let mut rng = Rng::new(91);
    let arm = PlanarArm::new([1.0, 0.8, 0.6, 0.4]).unwrap();
    let mut accepted = 0;
    for _ in 0..SAMPLES {
        let q = rng.joints::<4>(-PI, PI);
        let by_svd = smallest_singular_value_by_svd(&arm.jacobian(&q));
        let result = arm.configure(&q, &settings);
        // Clear of the threshold, where the closed form and the SVD could disagree in the last bit.
        if (by_svd - settings.min_singular_value).abs() < 1e-9 {
            continue;
        }
        if by_svd < settings.min_singular_value {
            assert!(
                matches!(result, Err(Unusable::IllConditioned { .. })),
                "q = {q:?}: {result:?}"
            );
            continue;
        }
        let (jacobian, sigma_min) = result.unwrap_or_else(|error| panic!("q = {q:?}: {error}"));
        assert_matrices_near(
            &jacobian,
            &arm.jacobian(&q),
            0.0,
            &format!("J at q = {q:?}"),
        );
        let closed_form = smallest_singular_value(&jacobian);
        assert_eq!(sigma_min.to_bits(), closed_form.to_bits(), "q = {q:?}");
        assert_near(
            sigma_min,
            by_svd,
            TOL,
            &format!("σ_min against the SVD, q = {q:?}"),
        );
        accepted += 1;
    }
    assert!(accepted > SAMPLES / 2, "only {accepted} accepted");
}

// ---------------------------------------------------------------------------------------------
// 10. Bad input: errors, never panics
// ---------------------------------------------------------------------------------------------

#[test]
fn invalid_link_lengths_are_errors_naming_the_link() {
    let cases = [
        ([f64::NAN, 1.0, 1.0], 0),
        ([1.0, 0.0, 1.0], 1),
        ([1.0, 1.0, -0.5], 2),
        ([1.0, f64::INFINITY, 1.0], 1),
        ([f64::NEG_INFINITY, 1.0, 1.0], 0),
    ];
    for (links, expected_link) in cases {
        let error = PlanarArm::new(links).unwrap_err();
        let KinematicsError::InvalidLinkLength { link, length } = error else {
            panic!("{links:?}: {error:?}");
        };
        assert_eq!(link, expected_link, "{links:?}");
        assert_eq!(length.to_bits(), links[link].to_bits(), "{links:?}");
        let message = error.to_string();
        assert!(
            message.contains(&format!("link {} ", expected_link + 1))
                && message.contains("positive"),
            "{message}"
        );
    }
    let error = PlanarArm::new([1.0]).unwrap_err();
    assert_eq!(error, KinematicsError::TooFewLinks { links: 1 });
    assert!(error.to_string().contains("at least 2"), "{error}");
}

#[test]
fn invalid_joint_limits_are_errors_naming_the_joint() {
    let error = JointLimits::new([-1.0, 0.5, -1.0], [1.0, 0.4, 1.0]).unwrap_err();
    assert!(
        matches!(error, KinematicsError::InvalidJointLimits { joint: 1, .. }),
        "{error:?}"
    );
    let message = error.to_string();
    assert!(
        message.contains("joint 2 ") && message.contains("0.5") && message.contains("28.648°"),
        "{message}"
    );
    let error = JointLimits::new([-1.0, -1.0], [1.0, f64::NAN]).unwrap_err();
    assert!(
        matches!(error, KinematicsError::InvalidJointLimits { joint: 1, .. }),
        "{error:?}"
    );
    assert!(JointLimits::symmetric([1.0, -0.1]).is_err());
    assert!(
        JointLimits::new([0.5; 2], [0.5; 2]).is_ok(),
        "a joint fixed at one angle is valid"
    );
}

#[test]
fn invalid_covariances_are_errors_naming_the_problem() {
    let not_symmetric = Covariance::<3>::from_row_slice(&[
        1.0, 0.0, 0.2, //
        0.0, 1.0, 0.0, //
        0.3, 0.0, 1.0,
    ])
    .unwrap_err();
    assert!(
        matches!(
            not_symmetric,
            CovarianceError::NotSymmetric {
                row: 0,
                column: 2,
                ..
            }
        ),
        "{not_symmetric:?}"
    );
    assert!(
        not_symmetric.to_string().contains("not symmetric"),
        "{not_symmetric}"
    );

    for variances in [[1.0, -1.0, 1.0], [1.0, 1.0, 0.0]] {
        let error = Covariance::diagonal(variances).unwrap_err();
        assert!(
            matches!(error, CovarianceError::NotPositiveDefinite { .. }),
            "{variances:?}: {error:?}"
        );
        assert!(
            error.to_string().contains("not positive definite"),
            "{error}"
        );
    }
    // Symmetric, positive diagonal, yet indefinite: eigenvalues 3 and −1.
    let indefinite = Covariance::<2>::from_row_slice(&[1.0, 2.0, 2.0, 1.0]).unwrap_err();
    assert!(
        matches!(indefinite, CovarianceError::NotPositiveDefinite { smallest_eigenvalue }
            if near(smallest_eigenvalue, -1.0, 1e-12)),
        "{indefinite:?}"
    );

    let mut with_nan = SMatrix::<f64, 3, 3>::identity();
    with_nan[(1, 2)] = f64::NAN;
    with_nan[(2, 1)] = f64::NAN;
    let error = Covariance::new(with_nan).unwrap_err();
    assert!(
        matches!(
            error,
            CovarianceError::NotFinite {
                row: 1,
                column: 2,
                ..
            }
        ),
        "{error:?}"
    );
    assert!(error.to_string().contains("NaN"), "{error}");
    assert!(Covariance::from_std_devs([1.0, f64::INFINITY]).is_err());

    let error = Covariance::<3>::from_row_slice(&[1.0; 8]).unwrap_err();
    assert_eq!(
        error,
        CovarianceError::WrongSize {
            joints: 3,
            expected: 9,
            got: 8
        }
    );
    let message = error.to_string();
    assert!(message.contains('9') && message.contains('8'), "{message}");
}

#[test]
fn unusable_messages_name_the_reason() {
    let settings = IkSettings::default();
    let arm = PlanarArm::new([1.0, 1.0, 1.0]).unwrap();
    let unreachable = arm.reachability(&Pose::new(5.0, 0.0, 0.0)).unwrap_err();
    assert!(
        unreachable.to_string().contains("out of reach"),
        "{unreachable}"
    );
    let singular = arm.configure(&Joints::zeros(), &settings).unwrap_err();
    assert!(singular.to_string().contains("singularity"), "{singular}");
    let limited = arm.with_limits(JointLimits::symmetric([PI, 0.5, PI]).unwrap());
    let outside = limited
        .configure(&Joints::from([0.1, 1.0, 0.1]), &settings)
        .unwrap_err();
    assert!(outside.to_string().contains("joint 2 "), "{outside}");
    let wrapped = KinematicsError::Unusable {
        pose: Pose::new(5.0, 0.0, 0.0),
        reason: unreachable,
    };
    assert!(wrapped.to_string().contains("out of reach"), "{wrapped}");
}

#[test]
fn non_finite_seeds_give_errors_not_panics() {
    let settings = IkSettings::default();
    let arm = PlanarArm::new([1.0, 0.8, 0.6, 0.4]).unwrap();
    let sigma = Covariance::from_std_devs([1.0; 4]).unwrap();
    let pose = arm.pose(&Joints::from([0.3, 0.5, -0.4, 0.2]));
    let nan_seed = Joints::from([0.1, f64::NAN, 0.2, 0.3]);
    let result = arm.solve_seeded(&pose, &nan_seed, &settings);
    assert!(
        matches!(result, Err(Unusable::NotConverged { .. })),
        "{result:?}"
    );
    let result = arm.solve_canonical(&pose, &nan_seed, &sigma, &settings);
    assert!(result.is_err(), "NaN reference: {result:?}");
}

#[test]
fn non_finite_poses_are_not_reachable() {
    let settings = IkSettings::default();
    let arm = PlanarArm::new([1.0, 0.8, 0.6, 0.4]).unwrap();
    let sigma = Covariance::from_std_devs([1.0; 4]).unwrap();
    for pose in [
        Pose::new(f64::NAN, 0.5, 0.0),
        Pose::new(0.5, 0.5, f64::NAN),
        Pose::new(f64::INFINITY, 0.5, 0.0),
    ] {
        // No configuration has a non-finite pose.
        assert!(!arm.is_reachable(&pose), "{pose:?} counts as reachable");
        let seeded = arm.solve_seeded(&pose, &Joints::zeros(), &settings);
        assert!(
            matches!(seeded, Err(Unusable::Unreachable { .. })),
            "{pose:?}: {seeded:?}"
        );
        let canonical = arm.solve_canonical(&pose, &Joints::zeros(), &sigma, &settings);
        assert!(
            matches!(canonical, Err(Unusable::Unreachable { .. })),
            "{pose:?}: {canonical:?}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// 11. Damped fallback at a singular seed
// ---------------------------------------------------------------------------------------------

/// Seeded IK from the stretched (singular) configuration: either a correct configuration or
/// `NotConverged` with finite errors; returns whether it converged.
fn solve_from_stretched<const N: usize>(arm: &PlanarArm<N>, pose: &Pose) -> bool {
    let what = format!("{N} links {:?}, pose {pose:?}", arm.links());
    match arm.solve_seeded(pose, &Joints::zeros(), &IkSettings::default()) {
        Ok(q) => {
            assert!(q.iter().all(|angle| angle.is_finite()), "{what}: {q:?}");
            assert_reaches(arm, &q, pose, &what);
            true
        }
        Err(Unusable::NotConverged {
            position_error,
            heading_error,
            ..
        }) => {
            assert!(
                position_error.is_finite() && heading_error.is_finite(),
                "{what}"
            );
            false
        }
        Err(other) => panic!("{what}: {other:?}"),
    }
}

fn check_damped_fallback<const N: usize>(seed: u64) -> (usize, usize) {
    let mut rng = Rng::new(seed);
    let arm = rng.arm::<N>();
    let (mut converged, mut tried) = (0, 0);
    for _ in 0..SAMPLES {
        let (_, pose) = well_conditioned_target(&arm, &mut rng, 0.1);
        converged += usize::from(solve_from_stretched(&arm, &pose));
        tried += 1;
    }
    // A small bend away from the stretched arm is an easy target: it must be reached.
    let easy = arm.pose(&Joints::from_fn(
        |joint, _| if joint == 1 { 0.4 } else { 0.1 },
    ));
    assert!(
        solve_from_stretched(&arm, &easy),
        "{N} links: easy target not reached"
    );
    (converged, tried)
}

#[test]
fn seeded_inverse_kinematics_leaves_a_singular_seed() {
    for (converged, tried) in [
        check_damped_fallback::<3>(111),
        check_damped_fallback::<4>(112),
        check_damped_fallback::<7>(113),
    ] {
        // Far targets may legitimately need more than the iteration cap, but the fallback must
        // make progress on most.
        assert!(
            converged * 2 > tried,
            "only {converged} of {tried} converged"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// A minimal JSON reader (there is no serde in the dependency graph this test can use)
// ---------------------------------------------------------------------------------------------

mod json {
    //! Objects, arrays, strings and numbers: all the fixture holds. Malformed input panics with
    //! the byte offset, which is the right failure for a test fixture.

    #[derive(Debug)]
    pub(super) enum Value {
        Number(f64),
        String(String),
        Array(Vec<Value>),
        Object(Vec<(String, Value)>),
    }

    impl Value {
        pub(super) fn parse(text: &str) -> Self {
            let mut parser = Parser {
                bytes: text.as_bytes(),
                position: 0,
            };
            let value = parser.value();
            parser.skip_whitespace();
            assert_eq!(parser.position, parser.bytes.len(), "trailing characters");
            value
        }

        pub(super) fn get(&self, key: &str) -> &Self {
            let Self::Object(fields) = self else {
                panic!("looking up {key:?} in a non-object");
            };
            fields
                .iter()
                .find(|(name, _)| name == key)
                .map_or_else(|| panic!("no key {key:?}"), |(_, value)| value)
        }

        pub(super) fn as_array(&self) -> &[Self] {
            let Self::Array(items) = self else {
                panic!("expected an array, got {self:?}");
            };
            items
        }

        pub(super) fn as_f64(&self) -> f64 {
            let Self::Number(number) = self else {
                panic!("expected a number, got {self:?}");
            };
            *number
        }

        pub(super) fn as_str(&self) -> &str {
            let Self::String(text) = self else {
                panic!("expected a string, got {self:?}");
            };
            text
        }

        pub(super) fn numbers(&self) -> Vec<f64> {
            self.as_array().iter().map(Self::as_f64).collect()
        }
    }

    struct Parser<'a> {
        bytes: &'a [u8],
        position: usize,
    }

    impl Parser<'_> {
        fn skip_whitespace(&mut self) {
            while self
                .bytes
                .get(self.position)
                .is_some_and(u8::is_ascii_whitespace)
            {
                self.position += 1;
            }
        }

        /// The next byte that is not whitespace, not consumed.
        fn peek(&mut self) -> u8 {
            self.skip_whitespace();
            *self
                .bytes
                .get(self.position)
                .expect("unexpected end of JSON")
        }

        /// Consumes the raw next byte (inside a string, whitespace included).
        fn next_byte(&mut self) -> u8 {
            let byte = *self.bytes.get(self.position).expect("unterminated string");
            self.position += 1;
            byte
        }

        fn expect(&mut self, byte: u8) {
            let found = self.peek();
            assert!(
                found == byte,
                "expected {:?} at byte {}, found {:?}",
                byte as char,
                self.position,
                found as char
            );
            self.position += 1;
        }

        fn value(&mut self) -> Value {
            match self.peek() {
                b'{' => Value::Object(self.sequence(b'{', b'}', |parser| {
                    let key = parser.string();
                    parser.expect(b':');
                    (key, parser.value())
                })),
                b'[' => Value::Array(self.sequence(b'[', b']', Self::value)),
                b'"' => Value::String(self.string()),
                _ => Value::Number(self.number()),
            }
        }

        /// `open item (, item)* close` or `open close`.
        fn sequence<T>(
            &mut self,
            open: u8,
            close: u8,
            mut item: impl FnMut(&mut Self) -> T,
        ) -> Vec<T> {
            self.expect(open);
            let mut items = Vec::new();
            if self.peek() == close {
                self.position += 1;
                return items;
            }
            loop {
                items.push(item(self));
                if self.peek() == b',' {
                    self.position += 1;
                } else {
                    self.expect(close);
                    return items;
                }
            }
        }

        fn string(&mut self) -> String {
            self.expect(b'"');
            let mut bytes = Vec::new();
            loop {
                match self.next_byte() {
                    b'"' => return String::from_utf8(bytes).expect("UTF-8 string"),
                    b'\\' => {
                        let unescaped = match self.next_byte() {
                            b'n' => '\n',
                            b't' => '\t',
                            b'r' => '\r',
                            b'u' => {
                                let hex = &self.bytes[self.position..self.position + 4];
                                self.position += 4;
                                let code = std::str::from_utf8(hex)
                                    .ok()
                                    .and_then(|hex| u32::from_str_radix(hex, 16).ok())
                                    .expect("\\u escape");
                                char::from_u32(code).unwrap_or(char::REPLACEMENT_CHARACTER)
                            }
                            other => char::from(other), // \" \\ \/
                        };
                        let mut buffer = [0; 4];
                        bytes.extend_from_slice(unescaped.encode_utf8(&mut buffer).as_bytes());
                    }
                    byte => bytes.push(byte),
                }
            }
        }

        fn number(&mut self) -> f64 {
            let start = self.position;
            while self
                .bytes
                .get(self.position)
                .is_some_and(|byte| b"+-.eE0123456789".contains(byte))
            {
                self.position += 1;
            }
            let text = std::str::from_utf8(&self.bytes[start..self.position]).expect("ASCII");
            text.parse()
                .unwrap_or_else(|_| panic!("bad number {text:?} at byte {start}"))
        }
    }
}
