//! Reachability and inverse kinematics of `covplan::kinematics`: reachability against the annulus
//! formula, unreachable poses refused, seeded and canonical solutions against closed-form elbow
//! solutions derived here (by another triangle than the crate's), joint limits, and the damped
//! fallback at a singular seed.
//!
//! Random inputs come from a seeded generator, so every run checks the same cases.

#![cfg(feature = "arm")]

mod common;

use std::f64::consts::PI;

use covplan::kinematics::{
    Covariance, IkSettings, JointLimits, Joints, PlanarArm, Pose, Unusable,
    smallest_singular_value, wrap_angle, wrap_joints,
};

use common::kinematics::{Rng, SAMPLES, TOL, assert_near, is_wrapped};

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
// Reachability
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
// Inverse kinematics on unreachable poses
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
// Inverse kinematics on reachable poses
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
// Damped fallback at a singular seed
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
