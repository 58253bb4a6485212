//! The task-space tensors of `covplan::metric` against textbook identities: frame invariance of
//! the lengths, the inverse-Jacobian sandwich of a square Jacobian, the determinant of 2- and
//! 3-link Jacobians, `M ⪰ M*`, and the isotropic covariance.
//!
//! Random inputs come from a seeded generator, so every run checks the same cases.

#![cfg(feature = "arm")]

mod common;

use std::f64::consts::PI;

use covplan::kinematics::{Covariance, Jacobian, smallest_singular_value};
use covplan::metric::{inverse_pullback, submersion, tensor_length};
use nalgebra::{Matrix2, Matrix3, Vector3};

use common::kinematics::{Rng, SAMPLES, TOL, assert_matrices_near, assert_near, world_to_body};

/// Below this `σ_min(J)` the tensors grow like `1/σ_min²` and a relative 1e-9 means nothing, so
/// the identity tests skip such configurations.
const WELL_CONDITIONED: f64 = 0.05;

// ---------------------------------------------------------------------------------------------
// Frame invariance of the tensor lengths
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
// Square Jacobians (3 links) and determinant oracles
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
// M ⪰ M*, and the isotropic covariance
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
