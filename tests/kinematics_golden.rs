//! Forward kinematics, the world, body and spatial Jacobians and the task-space tensors of
//! `covplan::metric` against golden vectors computed outside Rust
//! (`tests/fixtures/planar_vectors.json`), and the Jacobians against central finite differences
//! of forward kinematics.
//!
//! Random inputs come from a seeded generator, so every run checks the same cases.

#![cfg(feature = "arm")]

mod common;

use std::f64::consts::PI;

use covplan::kinematics::{Covariance, Jacobian, Joints, PlanarArm, Pose, wrap_angle};
use covplan::metric::{inverse_pullback, pushforward, submersion, tensor_length};
use nalgebra::{Matrix3, SMatrix, Vector3};

use common::kinematics::{
    Rng, SAMPLES, TOL, assert_matrices_near, assert_near, is_wrapped, world_to_body,
};
use json::Value;

/// Step of the central finite differences.
const FD_STEP: f64 = 1e-6;
/// Agreement asked of the finite differences: their truncation error is `O(h²) ≈ 1e-12`, their
/// rounding error about `ε·reach / h ≈ 1e-9`.
const FD_TOL: f64 = 1e-8;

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

// ---------------------------------------------------------------------------------------------
// Golden vectors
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
// Jacobians against finite differences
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
