//! The least Σ-length of a joint motion to a pose against brute force: the self-motion set's
//! closed form against forward kinematics, and the least motion against dense enumeration of
//! that set with every choice of turns.

#![cfg(feature = "arm")]

use std::f64::consts::{PI, TAU};

use covplan::kinematics::{
    Covariance, DEFAULT_GAP, IkSettings, JointLimits, Joints, KinematicsError, LeastMotion,
    MOST_BOXES, PlanarArm, Pose, wrap_angle, wrap_joints,
};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

fn random_arm<const N: usize>(rng: &mut StdRng) -> PlanarArm<N> {
    PlanarArm::new(std::array::from_fn(|_| rng.random_range(0.3..1.2))).unwrap()
}

fn random_joints<const N: usize>(rng: &mut StdRng) -> Joints<N> {
    Joints::from(std::array::from_fn(|_| rng.random_range(-PI..PI)))
}

/// A diagonal Σ or a correlated one (`A Aᵀ` plus a floor), mildly conditioned so that turns in
/// −2..=2 hold every optimum.
fn random_sigma<const N: usize>(rng: &mut StdRng, correlated: bool) -> Covariance<N> {
    let mut matrix = nalgebra::SMatrix::<f64, N, N>::zeros();
    for i in 0..N {
        matrix[(i, i)] = rng.random_range(0.2..1.5);
    }
    if correlated {
        let a = nalgebra::SMatrix::<f64, N, N>::from_fn(|_, _| rng.random_range(-0.4..0.4));
        matrix += a * a.transpose();
    }
    Covariance::new(matrix).unwrap()
}

fn poses_agree(a: &Pose, b: &Pose) -> bool {
    (a.x - b.x).abs() < 1e-9 && (a.y - b.y).abs() < 1e-9 && wrap_angle(a.phi - b.phi).abs() < 1e-9
}

/// The least Σ-length from `start` to `q` by brute force: every turn count in −2..=2 on each
/// joint, or none if `limited` (joints with limits move within them).
fn brute_distance<const N: usize>(
    sigma: &Covariance<N>,
    start: &Joints<N>,
    q: &Joints<N>,
    limited: bool,
) -> f64 {
    let mut best = f64::INFINITY;
    let reach: i32 = if limited { 0 } else { 2 };
    let width = (2 * reach + 1) as usize;
    for code in 0..width.pow(N as u32) {
        let mut delta = Joints::<N>::zeros();
        let mut rest = code;
        for j in 0..N {
            let turns = i32::try_from(rest % width).unwrap() - reach;
            rest /= width;
            delta[j] = wrap_angle(q[j]) - wrap_angle(start[j]) + TAU * f64::from(turns);
        }
        best = best.min(sigma.norm(&delta));
    }
    best
}

/// Every triple of `values`.
fn triples(values: &[f64]) -> Vec<(f64, f64, f64)> {
    let mut triples = Vec::new();
    for &a in values {
        for &b in values {
            for &c in values {
                triples.push((a, b, c));
            }
        }
    }
    triples
}

fn check_result<const N: usize>(
    arm: &PlanarArm<N>,
    sigma: &Covariance<N>,
    start: &Joints<N>,
    goal: &Pose,
    least: &LeastMotion<N>,
) {
    assert!(
        poses_agree(&arm.pose(&least.end), goal),
        "the end misses the goal"
    );
    let length = sigma.norm(&(least.end - start));
    assert!(
        (length - least.length).abs() < 1e-12,
        "{length} vs {}",
        least.length
    );
}

#[test]
fn the_completion_reaches_the_pose_and_contains_every_configuration_with_those_joints() {
    let mut rng = StdRng::seed_from_u64(1);
    for _ in 0..2000 {
        let arm = random_arm::<5>(&mut rng);
        let q = random_joints::<5>(&mut rng);
        let pose = arm.pose(&q);
        let found = arm.complete(&pose, &[q[0], q[1]]);
        let mut contains = false;
        for candidate in found.into_iter().flatten() {
            assert!(poses_agree(&arm.pose(&candidate), &pose));
            contains |= (0..5).all(|j| wrap_angle(candidate[j] - q[j]).abs() < 1e-9);
        }
        assert!(contains, "{q:?} is not among {found:?}");
    }
    let arm = PlanarArm::new([1.0, 1.0, 1.0]).unwrap();
    assert_eq!(arm.complete(&Pose::new(9.0, 0.0, 0.0), &[]), [None, None]);
    assert_eq!(
        arm.complete(&Pose::new(1.0, 0.0, 0.0), &[0.1]),
        [None, None]
    );
    // Stretched straight: the two bends are one.
    let [one, other] = arm.complete(&Pose::new(3.0, 0.0, 0.0), &[]);
    assert!(one.is_some() && other.is_none());
}

#[test]
fn three_links_the_least_motion_is_the_nearer_of_the_two_configurations() {
    let mut rng = StdRng::seed_from_u64(2);
    let mut checked = 0;
    for instance in 0..200 {
        let arm = random_arm::<3>(&mut rng);
        let sigma = random_sigma::<3>(&mut rng, instance % 2 == 1);
        let start = random_joints::<3>(&mut rng);
        let goal = arm.pose(&random_joints::<3>(&mut rng));
        let least = arm.least_motion(&sigma, &start, &goal).unwrap();
        check_result(&arm, &sigma, &start, &goal, &least);
        // Brute force over the configurations numerical IK finds from a grid of seeds.
        let mut brute = f64::INFINITY;
        let mut settings = IkSettings::default();
        settings.max_iterations = 400;
        let steps = [-2.5, -1.5, -0.5, 0.5, 1.5, 2.5];
        for (a, b, c) in triples(&steps) {
            let seed = Joints::from([a, b, c]);
            if let Ok(q) = arm.solve_seeded(&goal, &seed, &settings) {
                brute = brute.min(brute_distance(&sigma, &start, &q, false));
            }
        }
        if brute == f64::INFINITY {
            continue; // Newton did not converge from any seed (a near-singular goal).
        }
        checked += 1;
        // Numerical IK stops within 1e-10 of the pose, which leaves its configurations looser.
        assert!(
            (least.length - brute).abs() < 1e-7,
            "#{instance}: {} against {brute}",
            least.length
        );
    }
    assert!(checked > 190, "only {checked} instances checked");
}

#[test]
fn four_links_the_least_motion_matches_a_dense_enumeration_of_the_self_motion_set() {
    let mut rng = StdRng::seed_from_u64(3);
    for instance in 0..16 {
        let correlated = instance % 2 == 1;
        let arm = random_arm::<4>(&mut rng);
        let sigma = random_sigma::<4>(&mut rng, correlated);
        let start = random_joints::<4>(&mut rng);
        let goal = arm.pose(&random_joints::<4>(&mut rng));
        let least = arm.least_motion(&sigma, &start, &goal).unwrap();
        check_result(&arm, &sigma, &start, &goal, &least);
        let samples = 10_000;
        let mut brute = f64::INFINITY;
        for i in 0..samples {
            let free = -PI + TAU * f64::from(i) / f64::from(samples);
            for q in arm.complete(&goal, &[free]).into_iter().flatten() {
                // A diagonal Σ separates the joints: no turn beats each joint's wrapped
                // difference, so only a correlated one needs the turns enumerated.
                let wrapped = wrap_joints(&(q - start));
                let distance = if !correlated {
                    sigma.norm(&wrapped)
                } else if sigma.smallest_eigenvalue().sqrt() * wrapped.norm() < brute {
                    // Turning a joint by whole turns never shortens its wrapped difference, so
                    // this lower bound skips most enumerations.
                    brute_distance(&sigma, &start, &q, false)
                } else {
                    continue;
                };
                brute = brute.min(distance);
            }
        }
        assert!(
            least.length <= brute + 1e-9,
            "#{instance}: {} > {brute}",
            least.length
        );
        assert!(
            least.length >= brute - 1e-5,
            "#{instance}: {} < {brute}",
            least.length
        );
        check_certificate(&least, brute, correlated);
    }
}

/// The certified lower bound is below every configuration measured (`known`, the least of
/// them) and, for a diagonal Σ, within the default gap of the length.
fn check_certificate<const N: usize>(least: &LeastMotion<N>, known: f64, correlated: bool) {
    assert!(
        least.lower <= least.length && least.lower <= known + 1e-12,
        "lower {} above {known} or {}",
        least.lower,
        least.length
    );
    assert!(least.lower >= 0.0);
    if !correlated {
        assert!(least.boxes < MOST_BOXES, "{} boxes", least.boxes);
        assert!(
            least.lower >= (1.0 - DEFAULT_GAP) * least.length,
            "lower {} and length {}: wider than the gap",
            least.lower,
            least.length
        );
    }
}

#[test]
fn the_certificate_closes_to_the_gap_asked_for() {
    let mut rng = StdRng::seed_from_u64(8);
    for gap in [1e-2, 1e-4, 1e-6] {
        let arm = random_arm::<4>(&mut rng);
        let sigma = random_sigma::<4>(&mut rng, false);
        let start = random_joints::<4>(&mut rng);
        let goal = arm.pose(&random_joints::<4>(&mut rng));
        let least = arm.least_motion_within(&sigma, &start, &goal, gap).unwrap();
        assert!(least.lower <= least.length);
        assert!(
            least.lower >= (1.0 - gap) * least.length,
            "{gap}: {least:?}"
        );
        let uncertified = arm
            .least_motion_within(&sigma, &start, &goal, f64::INFINITY)
            .unwrap();
        assert_eq!((uncertified.lower, uncertified.boxes), (0.0, 0));
        assert!(uncertified.length >= least.length);
    }
    let arm = PlanarArm::new([1.0, 0.8, 0.6, 0.4]).unwrap();
    let sigma = Covariance::diagonal([1.0; 4]).unwrap();
    let start = Joints::from([0.0; 4]);
    for gap in [-1e-3, f64::NAN] {
        assert!(matches!(
            arm.least_motion_within(&sigma, &start, &Pose::new(1.0, 1.0, 0.0), gap),
            Err(KinematicsError::InvalidGap { .. })
        ));
    }
}

#[test]
fn five_links_the_least_motion_is_no_longer_than_the_motion_to_a_known_configuration() {
    let mut rng = StdRng::seed_from_u64(5);
    for instance in 0..6 {
        let arm = random_arm::<5>(&mut rng);
        let sigma = random_sigma::<5>(&mut rng, instance % 2 == 1);
        let start = random_joints::<5>(&mut rng);
        let known = random_joints::<5>(&mut rng);
        let goal = arm.pose(&known);
        let least = arm.least_motion(&sigma, &start, &goal).unwrap();
        check_result(&arm, &sigma, &start, &goal, &least);
        let to_known = brute_distance(&sigma, &start, &known, false);
        assert!(
            least.length <= to_known + 1e-9,
            "#{instance}: {} > {to_known}",
            least.length
        );
        // Five links: two free joints, where the budget may end the certificate first.
        assert!(least.lower <= least.length && least.lower <= to_known + 1e-12);
        assert!(least.lower >= 0.5 * least.length, "{least:?}");
    }
}

#[test]
fn with_limits_joints_move_within_them() {
    let mut rng = StdRng::seed_from_u64(4);
    let mut limited = 0;
    for _ in 0..300 {
        let bound = [PI * 0.9, PI * 0.8, PI * 0.8];
        let arm = random_arm::<3>(&mut rng).with_limits(JointLimits::symmetric(bound).unwrap());
        let sigma = random_sigma::<3>(&mut rng, true);
        let start = Joints::from(std::array::from_fn(|j| {
            rng.random_range(-bound[j]..bound[j])
        }));
        let goal = arm.pose(&random_joints::<3>(&mut rng));
        let within = |q: &Joints<3>| (0..3).all(|j| wrap_angle(q[j]).abs() <= bound[j]);
        let mut brute = f64::INFINITY;
        for q in arm.complete(&goal, &[]).into_iter().flatten() {
            if within(&q) {
                brute = brute.min(brute_distance(&sigma, &start, &q, true));
            }
        }
        match arm.least_motion(&sigma, &start, &goal) {
            Ok(least) => {
                check_result(&arm, &sigma, &start, &goal, &least);
                assert!(within(&least.end), "{:?} leaves the limits", least.end);
                assert!((least.length - brute).abs() < 1e-12);
                limited += 1;
            }
            Err(KinematicsError::NoConfigurationWithinLimits { .. }) => {
                assert!(brute.is_infinite());
            }
            Err(error) => panic!("{error}"),
        }
    }
    assert!(limited > 100);
}

#[test]
fn a_nearly_singular_sigma_ends_with_a_motion_no_longer_than_the_wrapped_one() {
    // A joint whose motion costs almost nothing: the turns' search is bounded, not endless.
    let arm = PlanarArm::new([1.0, 0.8, 0.6]).unwrap();
    let mut matrix = nalgebra::Matrix3::new(1.0, 0.5, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0, 1e-14);
    matrix[(0, 1)] = 0.999_999;
    matrix[(1, 0)] = 0.999_999;
    let sigma = Covariance::new(matrix).unwrap();
    let start = Joints::from([0.1, -0.2, 0.3]);
    let known = Joints::from([2.9, 1.0, -2.0]);
    let goal = arm.pose(&known);
    let least = arm.least_motion(&sigma, &start, &goal).unwrap();
    check_result(&arm, &sigma, &start, &goal, &least);
    assert!(least.length <= sigma.norm(&wrap_joints(&(known - start))) + 1e-12);
}

#[test]
fn on_arm_1_the_least_motion_turns_the_base_back_onto_the_other_elbow_branch() {
    // What the paper's results page says of arm 1's least motion.
    let scenario = covplan::paper::Scenario::arm1(false).unwrap();
    let start = scenario.start_joints().unwrap();
    let least = scenario
        .arm
        .least_motion(&scenario.sigma, &start, &scenario.goal)
        .unwrap();
    assert!((least.length - 1.768).abs() < 5e-4, "{}", least.length);
    assert!(
        (least.end[0] - start[0] + 1.30).abs() < 0.01,
        "{:?}",
        least.end
    );
    for joint in 1..4 {
        assert!(
            start[joint] * least.end[joint] < 0.0,
            "joint {joint}: {:?}",
            least.end
        );
    }
}

#[test]
fn bad_inputs_are_refused() {
    let arm = PlanarArm::new([1.0, 1.0, 1.0]).unwrap();
    let sigma = Covariance::diagonal([1.0, 1.0, 1.0]).unwrap();
    let start = Joints::from([0.0, 0.0, 0.0]);
    assert!(matches!(
        arm.least_motion(&sigma, &start, &Pose::new(5.0, 0.0, 0.0)),
        Err(KinematicsError::Unusable { .. })
    ));
    assert!(matches!(
        arm.least_motion(&sigma, &start, &Pose::new(f64::NAN, 0.0, 0.0)),
        Err(KinematicsError::NonFinitePose { .. })
    ));
    assert!(matches!(
        arm.least_motion(
            &sigma,
            &Joints::from([0.0, f64::INFINITY, 0.0]),
            &Pose::new(1.0, 0.0, 0.0)
        ),
        Err(KinematicsError::NonFiniteJoints { joint: 1, .. })
    ));
    let limited = arm.with_limits(JointLimits::symmetric([0.5, 0.5, 0.5]).unwrap());
    assert!(matches!(
        limited.least_motion(
            &sigma,
            &Joints::from([1.0, 0.0, 0.0]),
            &Pose::new(3.0, 0.0, 0.0)
        ),
        Err(KinematicsError::Unusable { .. })
    ));
    assert!(matches!(
        limited.least_motion(&sigma, &start, &Pose::new(-3.0, 0.0, PI)),
        Err(KinematicsError::NoConfigurationWithinLimits { .. })
    ));
}
