//! Spatial arms (`covplan::kinematics::spatial`): the Panda, UR5 and iiwa 14 against published
//! reference poses, an independent DH implementation written here with plain 4 × 4 arrays,
//! their URDF files, finite differences, and inverse kinematics on random reachable poses.

#![cfg(feature = "spatial")]
#![allow(clippy::float_cmp, reason = "exact values are what some checks assert")]

use std::f64::consts::{FRAC_PI_2, PI};

use covplan::kinematics::spatial::{
    ChainJoint, Dh, JointKind, STATIONARY, SpatialArm, SpatialError, models, twist_between,
};
use covplan::kinematics::{Covariance, IkSettings, Joints, Unusable};
use nalgebra::{Isometry3, Matrix3, SMatrix, Vector3};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

type Frame = [[f64; 4]; 4];

fn product(a: &Frame, b: &Frame) -> Frame {
    let mut c = [[0.0; 4]; 4];
    for (i, row) in c.iter_mut().enumerate() {
        for (j, entry) in row.iter_mut().enumerate() {
            *entry = (0..4).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

/// Standard DH: `Rz(θ) Tz(d) Tx(a) Rx(α)` written out (Spong, eq. 3.10).
fn standard(theta: f64, d: f64, a: f64, alpha: f64) -> Frame {
    let (st, ct, sa, ca) = (theta.sin(), theta.cos(), alpha.sin(), alpha.cos());
    [
        [ct, -st * ca, st * sa, a * ct],
        [st, ct * ca, -ct * sa, a * st],
        [0.0, sa, ca, d],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// Modified DH: `Rx(α) Tx(a) Rz(θ) Tz(d)` written out (Craig, eq. 3.6).
fn modified(alpha: f64, a: f64, theta: f64, d: f64) -> Frame {
    let (st, ct, sa, ca) = (theta.sin(), theta.cos(), alpha.sin(), alpha.cos());
    [
        [ct, -st, 0.0, a],
        [st * ca, ct * ca, -sa, -sa * d],
        [st * sa, ct * sa, ca, ca * d],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

fn reference_pose<const N: usize>(
    rows: &[Dh; N],
    q: &Joints<N>,
    craig: bool,
    tool_d: f64,
) -> Frame {
    let mut frame = [
        [1.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ];
    for (row, &angle) in rows.iter().zip(q.iter()) {
        let link = if craig {
            modified(row.alpha, row.a, angle + row.offset, row.d)
        } else {
            standard(angle + row.offset, row.d, row.a, row.alpha)
        };
        frame = product(&frame, &link);
    }
    product(&frame, &modified(0.0, 0.0, 0.0, tool_d))
}

fn frame_error(pose: &Isometry3<f64>, frame: &Frame) -> f64 {
    let m = pose.to_homogeneous();
    let mut worst: f64 = 0.0;
    for i in 0..3 {
        for j in 0..4 {
            worst = worst.max((m[(i, j)] - frame[i][j]).abs());
        }
    }
    worst
}

const PANDA_ROWS: [Dh; 7] = [
    Dh::new(0.0, 0.0, 0.333),
    Dh::new(0.0, -FRAC_PI_2, 0.0),
    Dh::new(0.0, FRAC_PI_2, 0.316),
    Dh::new(0.0825, FRAC_PI_2, 0.0),
    Dh::new(-0.0825, -FRAC_PI_2, 0.384),
    Dh::new(0.0, FRAC_PI_2, 0.0),
    Dh::new(0.088, FRAC_PI_2, 0.0),
];
const UR5_ROWS: [Dh; 6] = [
    Dh::new(0.0, FRAC_PI_2, 0.089_159),
    Dh::new(-0.425, 0.0, 0.0),
    Dh::new(-0.392_25, 0.0, 0.0),
    Dh::new(0.0, FRAC_PI_2, 0.109_15),
    Dh::new(0.0, -FRAC_PI_2, 0.094_65),
    Dh::new(0.0, 0.0, 0.0823),
];
const IIWA_ROWS: [Dh; 7] = [
    Dh::new(0.0, -FRAC_PI_2, 0.36),
    Dh::new(0.0, FRAC_PI_2, 0.0),
    Dh::new(0.0, FRAC_PI_2, 0.42),
    Dh::new(0.0, -FRAC_PI_2, 0.0),
    Dh::new(0.0, -FRAC_PI_2, 0.40),
    Dh::new(0.0, FRAC_PI_2, 0.0),
    Dh::new(0.0, 0.0, 0.126),
];

/// A configuration within the arm's limits (a margin inside them).
fn random_within<const N: usize>(arm: &SpatialArm<N>, rng: &mut StdRng) -> Joints<N> {
    let limits = arm.limits().expect("the models have limits");
    Joints::from_fn(|j, _| {
        let (lo, hi) = (limits.lower()[j].max(-PI), limits.upper()[j].min(PI));
        let margin = 0.05 * (hi - lo);
        rng.random_range(lo + margin..hi - margin)
    })
}

#[test]
fn the_models_match_their_makers_reference_poses() {
    let panda = models::panda().pose(&Joints::zeros());
    assert!((panda.translation.vector - Vector3::new(0.088, 0.0, 0.926)).norm() < 1e-12);
    let down = Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0);
    assert!((panda.rotation.to_rotation_matrix().into_inner() - down).amax() < 1e-12);

    let ur5 = models::ur5().pose(&Joints::zeros());
    let expected = Vector3::new(-0.817_25, -0.191_45, -0.005_491);
    assert!((ur5.translation.vector - expected).norm() < 1e-12, "{ur5}");

    let iiwa = models::iiwa14().pose(&Joints::zeros());
    assert!((iiwa.translation.vector - Vector3::new(0.0, 0.0, 1.306)).norm() < 1e-12);
    assert!(iiwa.rotation.angle() < 1e-12);

    // Franka's ready posture holds the flange in front of the base, pointing straight down.
    let ready = models::panda().pose(&Joints::from(models::PANDA_READY));
    let axis = ready.rotation * Vector3::z();
    assert!((axis + Vector3::z()).norm() < 1e-12, "{axis}");
    assert!(ready.translation.x > 0.25 && ready.translation.y.abs() < 1e-12);
}

#[test]
fn forward_kinematics_matches_an_independent_dh_implementation() {
    let mut rng = StdRng::seed_from_u64(21);
    for _ in 0..200 {
        let q = Joints::<7>::from_fn(|_, _| rng.random_range(-PI..PI));
        let panda = reference_pose(&PANDA_ROWS, &q, true, 0.107);
        assert!(frame_error(&models::panda().pose(&q), &panda) < 1e-12);
        let iiwa = reference_pose(&IIWA_ROWS, &q, false, 0.0);
        assert!(frame_error(&models::iiwa14().pose(&q), &iiwa) < 1e-12);
        let q6 = Joints::<6>::from_fn(|j, _| q[j]);
        let ur5 = reference_pose(&UR5_ROWS, &q6, false, 0.0);
        assert!(frame_error(&models::ur5().pose(&q6), &ur5) < 1e-12);
    }
    // Angle offsets enter as θ = q + offset in both conventions.
    let rows = PANDA_ROWS.map(|row| Dh { offset: 0.3, ..row });
    let arm = SpatialArm::from_modified_dh(&rows, Isometry3::translation(0.0, 0.0, 0.107)).unwrap();
    let q = Joints::<7>::from_fn(|j, _| 0.1 * j as f64);
    assert!(frame_error(&arm.pose(&q), &reference_pose(&rows, &q, true, 0.107)) < 1e-12);
    let rows = UR5_ROWS.map(|row| Dh {
        offset: -0.7,
        ..row
    });
    let arm = SpatialArm::from_dh(&rows, Isometry3::identity()).unwrap();
    let q = Joints::<6>::from_fn(|j, _| 0.2 * j as f64);
    assert!(frame_error(&arm.pose(&q), &reference_pose(&rows, &q, false, 0.0)) < 1e-12);
}

fn assert_same_chain<const N: usize>(urdf: &SpatialArm<N>, dh: &SpatialArm<N>, rng: &mut StdRng) {
    let (read, built) = (urdf.limits().unwrap(), dh.limits().unwrap());
    for j in 0..N {
        assert!(
            (read.lower()[j] - built.lower()[j]).abs() < 1e-12,
            "joint {j}"
        );
        assert!(
            (read.upper()[j] - built.upper()[j]).abs() < 1e-12,
            "joint {j}"
        );
    }
    for _ in 0..100 {
        let q = Joints::<N>::from_fn(|_, _| rng.random_range(-PI..PI));
        assert!(
            twist_between(&urdf.pose(&q), &dh.pose(&q)).amax() < 1e-12,
            "{q}"
        );
        assert!((urdf.jacobian(&q) - dh.jacobian(&q)).amax() < 1e-12);
    }
}

#[test]
fn each_urdf_file_gives_the_kinematics_of_its_dh_table() {
    let mut rng = StdRng::seed_from_u64(22);
    let panda = SpatialArm::<7>::from_urdf(models::PANDA_URDF, None).unwrap();
    assert_same_chain(&panda, &models::panda(), &mut rng);
    let ur5 = SpatialArm::<6>::from_urdf(models::UR5_URDF, Some("tool0")).unwrap();
    assert_same_chain(&ur5, &models::ur5(), &mut rng);
    // Written as KUKA draws it (axes z, y, z, −y, … on a vertical column), not as DH frames.
    let iiwa = SpatialArm::<7>::from_urdf(models::IIWA_URDF, None).unwrap();
    assert!(iiwa.joints().iter().any(|joint| joint.axis.y.abs() == 1.0));
    assert_same_chain(&iiwa, &models::iiwa14(), &mut rng);
}

/// Central differences of the pose: `(p(q + h) − p(q − h)) / 2h` and
/// `log(R(q + h) R(q − h)ᵀ) / 2h`.
fn numerical_jacobian<const N: usize>(arm: &SpatialArm<N>, q: &Joints<N>) -> SMatrix<f64, 6, N> {
    let h = 1e-6;
    let mut jacobian = SMatrix::<f64, 6, N>::zeros();
    for j in 0..N {
        let mut step = Joints::<N>::zeros();
        step[j] = h;
        let d = twist_between(&arm.pose(&(q - step)), &arm.pose(&(q + step)));
        jacobian.set_column(j, &(d / (2.0 * h)));
    }
    jacobian
}

fn check_jacobians<const N: usize>(arm: &SpatialArm<N>, rng: &mut StdRng) {
    for _ in 0..100 {
        let q = Joints::<N>::from_fn(|_, _| rng.random_range(-PI..PI));
        let (pose, world) = arm.pose_and_jacobian(&q);
        let error = (world - numerical_jacobian(arm, &q)).amax();
        assert!(error < 1e-7, "{error:e} at {q}");
        let rotation = pose.rotation.to_rotation_matrix().into_inner().transpose();
        let body = arm.body_jacobian(&q);
        for j in 0..N {
            let v: Vector3<f64> = world.fixed_view::<3, 1>(0, j).into();
            let w: Vector3<f64> = world.fixed_view::<3, 1>(3, j).into();
            let expected_v = rotation * v;
            let expected_w = rotation * w;
            for k in 0..3 {
                assert!((body[(k, j)] - expected_v[k]).abs() < 1e-12);
                assert!((body[(k + 3, j)] - expected_w[k]).abs() < 1e-12);
            }
        }
    }
}

#[test]
fn jacobians_match_finite_differences() {
    let mut rng = StdRng::seed_from_u64(23);
    check_jacobians(&models::panda(), &mut rng);
    check_jacobians(&models::ur5(), &mut rng);
    check_jacobians(&models::iiwa14(), &mut rng);
}

#[test]
fn prismatic_joints_and_fixed_joints_from_a_urdf() {
    let text = r#"<robot name="gantry">
        <link name="base"/><link name="carriage"/><link name="bracket"/><link name="arm"/>
        <link name="hand"/>
        <joint name="slide" type="prismatic">
            <parent link="base"/><child link="carriage"/>
            <origin xyz="0.1 0 0.2" rpy="0 0 0.3"/><axis xyz="1 1 0"/>
            <limit lower="-0.5" upper="0.5" effort="1" velocity="1"/>
        </joint>
        <joint name="mount" type="fixed">
            <parent link="carriage"/><child link="bracket"/>
            <origin xyz="0 0 0.1" rpy="0.2 -0.4 0"/>
        </joint>
        <joint name="turn" type="continuous">
            <parent link="bracket"/><child link="arm"/>
            <origin xyz="0.3 0 0"/><axis xyz="0 1 0"/>
        </joint>
        <joint name="tool" type="fixed">
            <parent link="arm"/><child link="hand"/><origin xyz="0 0 0.25"/>
        </joint>
    </robot>"#;
    let arm = SpatialArm::<2>::from_urdf(text, None).unwrap();
    assert_eq!(arm.joints()[0].kind, JointKind::Prismatic);
    assert!((arm.joints()[0].axis.x - 0.5_f64.sqrt()).abs() < 1e-15);
    let mut rng = StdRng::seed_from_u64(24);
    for _ in 0..20 {
        let q = Joints::<2>::new(rng.random_range(-0.5..0.5), rng.random_range(-PI..PI));
        assert!((arm.jacobian(&q) - numerical_jacobian(&arm, &q)).amax() < 1e-7);
    }
    // A slide of 0.4 m is not wrapped, and breaks no limit; 0.6 m does.
    assert_eq!(arm.wrapped(&Joints::<2>::new(4.0, 4.0))[0], 4.0);
    assert!(arm.check_limits(&Joints::<2>::new(0.4, 3.0)).is_ok());
    assert!(matches!(
        arm.check_limits(&Joints::<2>::new(0.6, 0.0)),
        Err(Unusable::OutsideJointLimits { joint: 0, .. })
    ));
}

#[test]
fn bad_descriptions_are_refused_with_what_to_fix() {
    let wrong = SpatialArm::<6>::from_urdf(models::PANDA_URDF, None).unwrap_err();
    assert!(
        matches!(&wrong, SpatialError::WrongJointCount { expected: 6, found: 7, tip, .. } if tip == "panda_link8"),
        "{wrong}"
    );
    assert!(matches!(
        SpatialArm::<7>::from_urdf(models::PANDA_URDF, Some("no_such_link")),
        Err(SpatialError::UnknownLink { .. })
    ));
    // A chain that stops early: the Panda to its fifth link has 5 moving joints.
    let five = SpatialArm::<5>::from_urdf(models::PANDA_URDF, Some("panda_link5")).unwrap();
    let full = models::panda();
    let q = Joints::<7>::from_fn(|j, _| 0.2 - 0.1 * j as f64);
    let q5 = Joints::<5>::from_fn(|j, _| q[j]);
    let points = full.joint_positions(&q);
    assert!((five.pose(&q5).translation.vector - points[5]).norm() < 1e-12);

    assert!(matches!(
        SpatialArm::<1>::from_urdf("<robot name='x'><link name=", None),
        Err(SpatialError::UnreadableUrdf { .. })
    ));
    let branching = r#"<robot name="y"><link name="a"/><link name="b"/><link name="c"/>
        <joint name="ab" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        <joint name="ac" type="revolute"><parent link="a"/><child link="c"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#;
    assert!(matches!(
        SpatialArm::<1>::from_urdf(branching, None),
        Err(SpatialError::Branching { .. })
    ));
    assert!(SpatialArm::<1>::from_urdf(branching, Some("c")).is_ok());
    let floating = branching.replace(
        r#"name="ac" type="revolute""#,
        r#"name="ac" type="floating""#,
    );
    assert!(matches!(
        SpatialArm::<1>::from_urdf(&floating, Some("c")),
        Err(SpatialError::UnsupportedJoint {
            kind: "floating",
            ..
        })
    ));
    let zero_axis = branching.replacen(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="0 0 0"/>"#, 1);
    assert!(matches!(
        SpatialArm::<1>::from_urdf(&zero_axis, Some("b")),
        Err(SpatialError::InvalidAxis { .. })
    ));
    let inverted = branching.replacen(r#"lower="-1" upper="1""#, r#"lower="1" upper="-1""#, 1);
    assert!(matches!(
        SpatialArm::<1>::from_urdf(&inverted, Some("b")),
        Err(SpatialError::InvalidLimits { .. })
    ));
    let unlimited = branching.replacen(
        r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#,
        "",
        1,
    );
    assert!(matches!(
        SpatialArm::<1>::from_urdf(&unlimited, Some("b")),
        Err(SpatialError::MissingLimits { .. })
    ));
    let rows = UR5_ROWS.map(|row| Dh { d: f64::NAN, ..row });
    assert!(matches!(
        SpatialArm::from_dh(&rows, Isometry3::identity()),
        Err(SpatialError::InvalidDh {
            joint: 0,
            parameter: "d",
            ..
        })
    ));
    let joint = ChainJoint::revolute_z(Isometry3::translation(f64::INFINITY, 0.0, 0.0));
    assert!(matches!(
        SpatialArm::new([joint], Isometry3::identity()),
        Err(SpatialError::NotFinite { joint: Some(0) })
    ));
}

/// The pose error of `q` for `target`: position (metres) and rotation angle (radians).
fn errors<const N: usize>(
    arm: &SpatialArm<N>,
    q: &Joints<N>,
    target: &Isometry3<f64>,
) -> (f64, f64) {
    let d = twist_between(&arm.pose(q), target);
    (d.fixed_rows::<3>(0).norm(), d.fixed_rows::<3>(3).norm())
}

fn check_seeded<const N: usize>(arm: &SpatialArm<N>, rng: &mut StdRng) {
    let settings = IkSettings::default();
    let mut solved = 0;
    for _ in 0..100 {
        let q = random_within(arm, rng);
        let target = arm.pose(&q);
        let seed = q + Joints::<N>::from_fn(|_, _| rng.random_range(-0.3..0.3));
        let result = arm.solve_seeded(&target, &seed, &settings);
        if let Ok(found) = result {
            let (position, rotation) = errors(arm, &found, &target);
            assert!(
                position < 1e-9 && rotation < 1e-9,
                "{position:e} {rotation:e}"
            );
            solved += 1;
        }
    }
    assert!(
        solved == 100,
        "seeded IK solved {solved} of 100 poses from a nearby seed"
    );
}

#[test]
fn seeded_ik_reaches_random_reachable_poses_within_1e_9() {
    let mut rng = StdRng::seed_from_u64(25);
    check_seeded(&models::panda(), &mut rng);
    check_seeded(&models::ur5(), &mut rng);
    check_seeded(&models::iiwa14(), &mut rng);
}

/// The self-motion direction of a `6 × 7` Jacobian, a unit vector of its null space: entry `k`
/// is `(−1)ᵏ` times the determinant of `J` without column `k` (the generalised cross product).
fn self_motion<const N: usize>(jacobian: &SMatrix<f64, 6, N>) -> nalgebra::DVector<f64> {
    let full = nalgebra::DMatrix::from_fn(6, N, |r, c| jacobian[(r, c)]);
    let null = nalgebra::DVector::from_fn(N, |k, _| {
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        sign * full.clone().remove_column(k).determinant()
    });
    null.normalize()
}

/// Canonical IK on random poses near the reference's workspace: every answer reaches its pose
/// within 1e-9, is the same bits when asked again, and (7 joints) is stationary for the
/// Σ-distance to the reference along the self-motion.
fn check_canonical<const N: usize>(
    arm: &SpatialArm<N>,
    reference: [f64; N],
    rng: &mut StdRng,
) -> usize {
    let settings = IkSettings::default();
    let sigma = Covariance::from_std_devs(std::array::from_fn(|j| 0.5 + 0.1 * j as f64)).unwrap();
    let reference = Joints::from(reference);
    let mut solved = 0;
    for _ in 0..100 {
        let q = reference + Joints::<N>::from_fn(|_, _| rng.random_range(-0.5..0.5));
        let target = arm.pose(&q);
        let Ok(found) = arm.solve_canonical(&target, &reference, &sigma, &settings) else {
            continue;
        };
        solved += 1;
        let (position, rotation) = errors(arm, &found, &target);
        assert!(
            position < 1e-9 && rotation < 1e-9,
            "{position:e} {rotation:e}"
        );
        let again = arm
            .solve_canonical(&target, &reference, &sigma, &settings)
            .unwrap();
        assert_eq!(again.map(f64::to_bits), found.map(f64::to_bits));
        if N > 6 {
            // The facing reference: the reference turned at the base towards the target, then
            // at the last joint by the part of the remaining rotation along its axis.
            let end = arm.pose(&reference).translation.vector;
            let mut facing = reference;
            facing[0] += target.translation.y.atan2(target.translation.x) - end.y.atan2(end.x);
            facing = arm.wrapped(&facing);
            let remaining = (target.rotation * arm.pose(&facing).rotation.inverse()).scaled_axis();
            let axis = arm
                .jacobian(&facing)
                .fixed_view::<3, 1>(3, N - 1)
                .into_owned();
            facing[N - 1] += remaining.dot(&axis);
            let mut facing = arm.wrapped(&facing);
            if let (false, Some(limits)) = (arm.turns_freely(N - 1), arm.limits()) {
                let (lower, upper) = (limits.lower()[N - 1], limits.upper()[N - 1]);
                if facing[N - 1] > upper {
                    let past = facing[N - 1] - upper;
                    let short = lower + std::f64::consts::TAU - facing[N - 1];
                    facing[N - 1] = if past <= short { upper } else { lower };
                }
            }
            let from_reference = arm.step(&facing, &found);
            let null = self_motion(&arm.jacobian(&found));
            let gradient = sigma.matrix() * from_reference;
            let gradient = nalgebra::DVector::from_fn(N, |k, _| gradient[k]);
            assert!(
                null.dot(&gradient).abs() < 100.0 * STATIONARY,
                "not stationary: {}",
                null.dot(&gradient)
            );
        }
    }
    solved
}

#[test]
fn canonical_ik_is_route_independent_and_nearest_the_reference() {
    let mut rng = StdRng::seed_from_u64(26);
    let panda = check_canonical(&models::panda(), models::PANDA_READY, &mut rng);
    let ur5 = check_canonical(&models::ur5(), models::UR5_HOME, &mut rng);
    let iiwa = check_canonical(&models::iiwa14(), models::IIWA_READY, &mut rng);
    assert!(
        panda == 100 && ur5 == 100 && iiwa == 100,
        "{panda} {ur5} {iiwa}"
    );
}

#[test]
fn unreachable_and_non_finite_poses_are_errors_not_panics() {
    let arm = models::panda();
    let settings = IkSettings::default();
    let sigma = Covariance::from_std_devs([0.5; 7]).unwrap();
    let far = Isometry3::translation(2.0, 0.0, 0.5);
    assert!(matches!(
        arm.solve_seeded(&far, &Joints::zeros(), &settings),
        Err(Unusable::BeyondReach { .. })
    ));
    let nan = Isometry3::translation(f64::NAN, 0.0, 0.5);
    let ready = Joints::from(models::PANDA_READY);
    assert!(matches!(
        arm.solve_canonical(&nan, &ready, &sigma, &settings),
        Err(Unusable::BeyondReach { .. })
    ));
    // Within the reach sphere but not reachable with this orientation and the limits.
    let behind = Isometry3::new(Vector3::new(0.0, 0.0, 1.2), Vector3::zeros());
    assert!(
        arm.solve_canonical(&behind, &ready, &sigma, &settings)
            .is_err()
    );
    let nan_seed = Joints::from_fn(|_, _| f64::NAN);
    let target = arm.pose(&ready);
    assert!(matches!(
        arm.solve_seeded(&target, &nan_seed, &settings),
        Err(Unusable::NotConverged { .. })
    ));
}

#[test]
fn configure_refuses_singular_configurations_and_limits() {
    let arm = models::panda();
    let settings = IkSettings::default();
    // Stretched straight up: joints 1, 3, 5, 7 all turn about the vertical, a singularity.
    assert!(matches!(
        arm.configure(&Joints::zeros(), &settings),
        Err(Unusable::IllConditioned { .. })
    ));
    let ready = Joints::from(models::PANDA_READY);
    let jacobian = arm.configure(&ready, &settings).unwrap();
    assert!(covplan::kinematics::spatial::smallest_singular_value(&jacobian) >= 0.05);
    // Joint 6's range [−1°, 215°] reaches past π: 200° is inside, −100° outside.
    let mut high = ready;
    high[5] = 200_f64.to_radians();
    assert!(arm.check_limits(&high).is_ok());
    high[5] = -100_f64.to_radians();
    assert!(arm.check_limits(&high).is_err());
    assert!(!arm.turns_freely(5) && models::ur5().turns_freely(0));
    let mut beyond = ready;
    beyond[3] = -0.01;
    assert!(matches!(
        arm.configure(&beyond, &settings),
        Err(Unusable::OutsideJointLimits { joint: 3, .. })
    ));
}
