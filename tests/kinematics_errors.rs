//! `PlanarArm::configure` against singular and out-of-limit configurations (the smallest singular
//! value against nalgebra's SVD), and bad input to `covplan::kinematics`: errors naming the
//! problem, never panics.
//!
//! Random inputs come from a seeded generator, so every run checks the same cases.

#![cfg(feature = "arm")]

mod common;

use std::f64::consts::PI;

use covplan::kinematics::{
    Covariance, CovarianceError, IkSettings, Jacobian, JointLimits, Joints, KinematicsError,
    PlanarArm, Pose, Unusable, smallest_singular_value,
};
use nalgebra::{DMatrix, SMatrix};

use common::kinematics::{Rng, SAMPLES, TOL, assert_matrices_near, assert_near, near};

/// The smallest singular value by nalgebra's SVD (an oracle for the crate's closed form).
fn smallest_singular_value_by_svd<const N: usize>(jacobian: &Jacobian<N>) -> f64 {
    DMatrix::from_iterator(3, N, jacobian.iter().copied())
        .singular_values()
        .min()
}

// ---------------------------------------------------------------------------------------------
// configure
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
// Bad input: errors, never panics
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
