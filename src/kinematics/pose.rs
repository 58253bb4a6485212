//! Poses in the plane and angles wrapped to one turn.

use std::f64::consts::{PI, TAU};
use std::fmt;

/// A pose in the plane: position `(x, y)` and heading `phi` (radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// x position.
    pub x: f64,
    /// y position.
    pub y: f64,
    /// Heading, radians.
    pub phi: f64,
}

impl Pose {
    /// The pose at `(x, y)` with heading `phi`.
    pub const fn new(x: f64, y: f64, phi: f64) -> Self {
        Self { x, y, phi }
    }

    /// `to − self` as an increment `[Δx, Δy, Δφ]`, with `Δφ` wrapped to (−π, π].
    pub fn difference(&self, to: &Self) -> [f64; 3] {
        [to.x - self.x, to.y - self.y, wrap_angle(to.phi - self.phi)]
    }

    /// Whether all three coordinates are finite.
    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.phi.is_finite()
    }
}

/// `angle` wrapped to (−π, π].
#[inline]
pub fn wrap_angle(angle: f64) -> f64 {
    if angle > -PI && angle <= PI {
        return angle;
    }
    // One turn out, the usual case, skips the rounding (a library call on baseline x86-64): there
    // `(angle / TAU).round()` is ±1, so this is the general formula's result bit for bit.
    let wrapped = if angle > PI && angle < 2.5 * PI {
        angle - TAU
    } else if angle <= -PI && angle > -2.5 * PI {
        angle + TAU
    } else {
        angle - TAU * (angle / TAU).round()
    };
    if wrapped <= -PI {
        wrapped + TAU
    } else if wrapped > PI {
        wrapped - TAU
    } else {
        wrapped
    }
}

/// `x` as a message shows it: as written for ordinary magnitudes, in exponent form when the
/// plain form would run to hundreds of digits.
pub fn shown(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-5..1e16).contains(&x.abs()) {
        x.to_string()
    } else {
        format!("{x:e}")
    }
}

/// `x` to `precision` decimals, or in exponent form when that would run to hundreds of digits.
fn shown_to(x: f64, precision: usize) -> String {
    if x == 0.0 || !x.is_finite() || (1e-5..1e16).contains(&x.abs()) {
        format!("{x:.precision$}")
    } else {
        format!("{x:.precision$e}")
    }
}

/// `(x, y, φ°)`: the heading in degrees, as scenario files write it, each number to the
/// formatter's precision (shortest round-trip digits by default; exponent form for magnitudes
/// that would otherwise print hundreds of digits).
impl fmt::Display for Pose {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [x, y, phi] = [self.x, self.y, self.phi.to_degrees()];
        match f.precision() {
            Some(p) => write!(
                f,
                "({}, {}, {}°)",
                shown_to(x, p),
                shown_to(y, p),
                shown_to(phi, p)
            ),
            None => write!(f, "({}, {}, {}°)", shown(x), shown(y), shown(phi)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_angle_one_turn_out_is_the_general_formula_bit_for_bit() {
        let general = |angle: f64| {
            let wrapped = angle - TAU * (angle / TAU).round();
            if wrapped <= -PI {
                wrapped + TAU
            } else if wrapped > PI {
                wrapped - TAU
            } else {
                wrapped
            }
        };
        let mut edges = vec![PI, -PI, 2.5 * PI, -2.5 * PI, 3.0 * PI, -3.0 * PI];
        edges.extend(
            edges
                .clone()
                .iter()
                .flat_map(|a| [a.next_up(), a.next_down()]),
        );
        let sweep = (0..20_000).map(|i| -9.0 + f64::from(i) * 9e-4);
        for angle in edges.into_iter().chain(sweep) {
            if angle > -PI && angle <= PI {
                continue;
            }
            assert_eq!(
                wrap_angle(angle).to_bits(),
                general(angle).to_bits(),
                "{angle}"
            );
        }
    }

    #[test]
    fn poses_display_their_heading_in_degrees() {
        let pose = Pose::new(1.5, -0.25, PI / 2.0);
        assert_eq!(pose.to_string(), "(1.5, -0.25, 90°)");
        assert_eq!(format!("{pose:.2}"), "(1.50, -0.25, 90.00°)");
        let far = Pose::new(1e300, -1e-300, 0.0);
        assert_eq!(far.to_string(), "(1e300, -1e-300, 0°)");
        assert_eq!(format!("{far:.1}"), "(1.0e300, -1.0e-300, 0.0°)");
    }
}
