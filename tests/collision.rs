//! Collision tests (`covplan::collision`) through the public API, on cases computed by hand: a
//! 2-link arm `[1, 1]` among circles, rotated boxes and polygons at known distances, a folded
//! 4-link arm touching itself, rejected obstacles, the spacing of motion checks, and the module's
//! promise that a motion check misses no collision (against dense sampling, on random motions).
//!
//! Every check thickens the links to a half-width of `thickness / 2 + resolution / 2` (the
//! margin); the tests set both, so the margin is known exactly.

#![cfg(feature = "arm")]

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI, SQRT_2, TAU};

use covplan::collision::{CollisionError, Contact, Obstacle, Workspace};
use covplan::kinematics::{Joints, PlanarArm, wrap_joints};

fn two_link() -> PlanarArm<2> {
    PlanarArm::new([1.0, 1.0]).unwrap()
}

/// A workspace with links of `thickness` checked at `resolution`.
fn workspace(obstacles: Vec<Obstacle>, thickness: f64, resolution: f64) -> Workspace {
    Workspace::new(obstacles)
        .and_then(|w| w.with_thickness(thickness))
        .and_then(|w| w.with_resolution(resolution))
        .unwrap()
}

fn circle(x: f64, y: f64, radius: f64) -> Obstacle {
    Obstacle::Circle {
        center: [x, y],
        radius,
    }
}

fn polygon(vertices: &[[f64; 2]]) -> Obstacle {
    Obstacle::Polygon {
        vertices: vertices.to_vec(),
    }
}

const STRETCHED: [f64; 2] = [0.0, 0.0];

/// What the 2-link arm at `q` touches among `obstacles`.
fn contact(
    obstacles: Vec<Obstacle>,
    thickness: f64,
    resolution: f64,
    q: [f64; 2],
) -> Option<Contact> {
    workspace(obstacles, thickness, resolution).collision(&two_link(), &Joints::from(q))
}

fn on(link: usize, obstacle: usize) -> Contact {
    Contact::Obstacle { link, obstacle }
}

/// A gap of exactly the margin is the boundary: a circle whose gap to the stretched arm is a
/// micrometre less than `thickness / 2 + resolution / 2` touches, one a micrometre more does not;
/// both halves of the margin count; links are capsules (round at the tip).
#[test]
fn circles_touch_within_the_margin_and_not_beyond() {
    // Margin 0.05 + 0.01 = 0.06. The centres are 0.3 from the arm: gap = 0.3 − radius.
    let (thickness, resolution, margin) = (0.1, 0.02, 0.06);
    let touching = 0.3 - margin + 1e-6;
    let clear = 0.3 - margin - 1e-6;
    let at = |x, y, radius| contact(vec![circle(x, y, radius)], thickness, resolution, STRETCHED);
    // Beside the first link, beside the second, and beyond the tip (2, 0) diagonally, where the
    // capsule's round end decides.
    let tip = (2.0 + 0.3 / SQRT_2, 0.3 / SQRT_2);
    for (x, y, link) in [(0.5, 0.3, 0), (1.5, -0.3, 1), (tip.0, tip.1, 1)] {
        assert_eq!(at(x, y, touching), Some(on(link, 0)), "({x}, {y})");
        assert_eq!(at(x, y, clear), None, "({x}, {y})");
    }

    // A gap of 0.055: inside the margin 0.06, outside either half of it alone (0.0500…, 0.01).
    let gap = vec![circle(1.5, 0.3, 0.245)];
    assert_eq!(at(1.5, 0.3, 0.245), Some(on(1, 0)));
    assert_eq!(contact(gap.clone(), thickness, 1e-9, STRETCHED), None);
    assert_eq!(contact(gap, 0.0, resolution, STRETCHED), None);
}

/// A box turned by 45° is a diamond: with the second link upright at x = 1, a diamond centred
/// 0.12 to its right with half-diagonal 0.15 reaches x = 0.97 and crosses it, while the same box
/// unturned reaches only 1.12 − 0.15/√2 ≈ 1.014, beyond the margin 0.005. The first link (y = 0)
/// is 0.35 below the diamond.
#[test]
fn a_rotated_box_is_hit_only_by_the_second_link() {
    let side = 0.15 * SQRT_2;
    let turned = |angle: f64| Obstacle::Box {
        center: [1.12, 0.5],
        size: [side, side],
        angle,
    };
    let upright = [0.0, FRAC_PI_2];
    assert_eq!(
        contact(vec![turned(FRAC_PI_4)], 0.0, 0.01, upright),
        Some(on(1, 0))
    );
    assert_eq!(contact(vec![turned(0.0)], 0.0, 0.01, upright), None);
    // A quarter turn more is the same diamond.
    assert_eq!(
        contact(vec![turned(3.0 * FRAC_PI_4)], 0.0, 0.01, upright),
        Some(on(1, 0))
    );
}

/// Polygons may be given clockwise: a clockwise triangle across the second link is hit as its
/// counter-clockwise reverse is, and a clockwise pentagon that holds the whole arm, 0.5 from
/// every edge, is a contact though no link comes near its boundary.
#[test]
fn clockwise_polygons_are_hit_on_their_edges_and_inside() {
    let triangle = [[1.4, -0.2], [1.5, 0.2], [1.6, -0.2]];
    let mut reversed = triangle;
    reversed.reverse();
    for vertices in [triangle, reversed] {
        assert_eq!(
            contact(vec![polygon(&vertices)], 0.0, 0.01, STRETCHED),
            Some(on(1, 0))
        );
    }
    // Raised 0.3 the triangle's lowest edge is 0.1 above the arm.
    let raised = triangle.map(|[x, y]| [x, y + 0.3]);
    assert_eq!(contact(vec![polygon(&raised)], 0.0, 0.01, STRETCHED), None);

    let around = [
        [-0.5, -0.5],
        [-0.5, 0.5],
        [1.0, 0.8],
        [2.5, 0.5],
        [2.5, -0.5],
    ];
    assert_eq!(
        contact(vec![polygon(&around)], 0.0, 0.01, STRETCHED),
        Some(on(0, 0))
    );
}

/// The contact names the obstacle by its index in the workspace, and the first found: links
/// from the base outwards, then obstacles in order.
#[test]
fn contacts_name_the_obstacle_by_index() {
    let far = vec![
        circle(0.0, 2.0, 0.2),
        Obstacle::Box {
            center: [-1.5, -1.5],
            size: [0.4, 0.4],
            angle: 0.3,
        },
    ];
    let on_link_1 = circle(1.5, 0.1, 0.2);
    let on_link_0 = circle(0.5, -0.1, 0.2);
    assert_eq!(contact(far.clone(), 0.0, 0.01, STRETCHED), None);
    let one = [far.clone(), vec![on_link_1.clone()]].concat();
    assert_eq!(contact(one, 0.0, 0.01, STRETCHED), Some(on(1, 2)));
    // Obstacle 3 touches link 0, which is checked before link 1.
    let both = [far, vec![on_link_1, on_link_0]].concat();
    let found = contact(both, 0.0, 0.01, STRETCHED);
    assert_eq!(found, Some(on(0, 3)));
    assert_eq!(
        found.unwrap().to_string(),
        "link 1 collides with obstacle 4 (counting both from 1)"
    );
}

/// Folded `[0, 3π/4, 3π/4, 0]`, the 4-link arm's third link runs straight down from
/// `(1 − √½, √½)` to `(1 − √½, √½ − 1)` and so crosses the first link (the x axis from 0 to 1);
/// the fourth continues down, 0.29 clear of the first. Only the self-collision test sees it.
#[test]
fn a_folded_arm_collides_with_itself_when_asked() {
    let arm = PlanarArm::new([1.0; 4]).unwrap();
    let q = Joints::from([0.0, 3.0 * FRAC_PI_4, 3.0 * FRAC_PI_4, 0.0]);
    let checking = workspace(Vec::new(), 0.0, 0.01).with_self_collision(true);
    let found = checking.collision(&arm, &q);
    assert_eq!(
        found,
        Some(Contact::SelfCollision {
            first: 0,
            second: 2
        })
    );
    assert_eq!(
        found.unwrap().to_string(),
        "links 1 and 3 collide with each other (counting from 1 at the base)"
    );
    assert_eq!(
        checking
            .clone()
            .with_self_collision(false)
            .collision(&arm, &q),
        None
    );
    assert!(checking.can_collide() && !workspace(Vec::new(), 0.0, 0.01).can_collide());
}

/// Neighbouring links share a joint, so they always touch; they are never reported, even folded
/// flat onto each other. A 3-link zig-zag has its outer links parallel, sin(0.1π) ≈ 0.309 apart:
/// two capsules touch when that is within a thickness plus a resolution (each link's half-width
/// is half of it), so thickness 0.3 touches and 0.28 does not; bent the other way its third link
/// crosses the first.
#[test]
fn adjacent_links_are_never_reported() {
    let checking = |thickness| workspace(Vec::new(), thickness, 0.02).with_self_collision(true);
    let folded = Joints::from([0.3, PI]);
    assert_eq!(checking(0.05).collision(&two_link(), &folded), None);
    let arm = PlanarArm::new([1.0; 3]).unwrap();
    let bend = 0.9 * PI;
    let zig_zag = Joints::from([0.0, bend, -bend]);
    let crossed = Some(Contact::SelfCollision {
        first: 0,
        second: 2,
    });
    assert_eq!(checking(0.28).collision(&arm, &zig_zag), None);
    assert_eq!(checking(0.3).collision(&arm, &zig_zag), crossed);
    let bent = Joints::from([0.0, bend, bend]);
    assert_eq!(checking(0.0).collision(&arm, &bent), crossed);
}

/// Bad obstacles and settings are rejected with the obstacle's index, not used.
#[test]
fn invalid_obstacles_are_rejected_with_their_index() {
    let ok = circle(0.0, 2.0, 0.2);
    let error = |obstacles: Vec<Obstacle>| Workspace::new(obstacles).unwrap_err();
    assert_eq!(
        error(vec![ok.clone(), circle(1.0, 1.0, 0.0)]),
        CollisionError::NonPositiveSize {
            obstacle: 1,
            value: 0.0
        }
    );
    assert_eq!(
        error(vec![circle(f64::NAN, 1.0, 0.3)]),
        CollisionError::NonFinite { obstacle: 0 }
    );
    let flat = Obstacle::Box {
        center: [0.0, 0.0],
        size: [1.0, -1.0],
        angle: 0.0,
    };
    assert_eq!(
        error(vec![ok.clone(), ok.clone(), ok.clone(), flat]),
        CollisionError::NonPositiveSize {
            obstacle: 3,
            value: -1.0
        }
    );
    let spun = Obstacle::Box {
        center: [0.0, 0.0],
        size: [1.0, 1.0],
        angle: f64::INFINITY,
    };
    assert_eq!(error(vec![spun]), CollisionError::NonFinite { obstacle: 0 });

    // An arrowhead, concave at (0.5, 0.3); a segment.
    let concave = polygon(&[[0.0, 0.0], [0.5, 0.3], [1.0, 0.0], [0.5, 1.0]]);
    let segment = polygon(&[[0.0, 0.0], [1.0, 0.0]]);
    for (obstacles, index) in [
        (vec![ok.clone(), ok.clone(), concave], 2),
        (vec![segment], 0),
    ] {
        let error = error(obstacles);
        assert!(
            matches!(error, CollisionError::NotConvex { obstacle, .. } if obstacle == index),
            "{error:?}"
        );
        assert!(
            error
                .to_string()
                .starts_with(&format!("obstacle {index} is not a convex polygon"))
        );
    }

    let empty = || Workspace::new(Vec::new()).unwrap();
    assert_eq!(
        empty().with_thickness(-1.0),
        Err(CollisionError::InvalidThickness { value: -1.0 })
    );
    assert!(matches!(
        empty().with_thickness(f64::NAN),
        Err(CollisionError::InvalidThickness { .. })
    ));
    assert_eq!(
        empty().with_resolution(0.0),
        Err(CollisionError::InvalidResolution { value: 0.0 })
    );
    assert!(matches!(
        empty().with_resolution(f64::INFINITY),
        Err(CollisionError::InvalidResolution { .. })
    ));
}

/// How many configurations a motion check visits among no obstacles.
fn checks<const N: usize>(links: [f64; N], from: [f64; N], to: [f64; N], resolution: f64) -> u32 {
    let arm = PlanarArm::new(links).unwrap();
    let free = workspace(Vec::new(), 0.0, resolution);
    let (hit, checked) = free.motion_collision(&arm, &Joints::from(from), &Joints::from(to));
    assert_eq!(hit, None);
    checked
}

/// The interior configurations a motion check visits: `ceil(travel / resolution) − 1`, where
/// `travel = Σ |Δq_i| · (l_i + … + l_N)` bounds how far any point of the arm moves. The values
/// are binary fractions, so the quotients are exact.
#[test]
fn motion_checks_are_spaced_by_the_resolution() {
    // 0.5·2 + 0.25·1 = 1.25 = 10 resolutions: 10 intervals, 9 interior checks.
    assert_eq!(checks([1.0, 1.0], [0.0, 0.0], [0.5, -0.25], 0.125), 9);
    // 0.5·2 + 0.375·1 = 1.375 = 5.5 resolutions: 6 intervals.
    assert_eq!(checks([1.0, 1.0], [0.0, 0.0], [-0.5, 0.375], 0.25), 5);
    // Levers 1.75, 0.75, 0.25: 0.4375 + 0.375 + 0.25 = 1.0625 = 17 resolutions.
    assert_eq!(
        checks([1.0, 0.5, 0.25], [0.1, 0.2, 0.3], [0.35, -0.3, 1.3], 0.0625),
        16
    );
    // From 3 to −3 the short way round is 2π − 6 ≈ 0.283 rad: travel 0.566 = 4.53 resolutions.
    assert_eq!((2.0 * (TAU - 6.0) / 0.125).ceil() as u32, 5);
    assert_eq!(checks([1.0, 1.0], [3.0, 0.0], [-3.0, 0.0], 0.125), 4);
    // No motion, no check.
    assert_eq!(checks([1.0, 1.0], [0.4, 0.4], [0.4, 0.4], 0.125), 0);
}

/// A wall 0.002 thick lying along the x axis from 1.5 to 2.5: the stretched arm swinging from
/// −0.5 to 0.61 rad at the base sweeps through it, though neither end is near it. The check's
/// 45 intervals (travel 2.22 over 0.05) put no configuration on the wall: the nearest, at
/// −0.0067 rad, is 0.009 clear of it, and the margin (0.025) is what catches it there, the 20th.
#[test]
fn a_motion_through_a_thin_wall_is_caught() {
    let arm = two_link();
    let wall = vec![Obstacle::Box {
        center: [2.0, 0.0],
        size: [1.0, 0.002],
        angle: 0.0,
    }];
    let checking = workspace(wall.clone(), 0.0, 0.05);
    let (from, to) = (Joints::from([-0.5, 0.0]), Joints::from([0.61, 0.0]));
    assert_eq!(checking.collision(&arm, &from), None);
    assert_eq!(checking.collision(&arm, &to), None);
    assert_eq!(
        checking.motion_collision(&arm, &from, &to),
        (Some(on(1, 0)), 20)
    );
    assert_eq!(
        checking.motion_collision(&arm, &to, &from).0,
        Some(on(1, 0))
    );

    // Without the margin the same configurations all miss the wall.
    let exact = workspace(wall, 0.0, 1e-9);
    for k in 1..45 {
        let q = from + (to - from) * (f64::from(k) / 45.0);
        assert_eq!(exact.collision(&arm, &q), None, "check {k}");
    }
    // The straight arm at angle 0 lies in the wall.
    assert_eq!(
        exact.collision(&arm, &Joints::from([0.0, 0.0])),
        Some(on(1, 0))
    );
}

/// A small deterministic generator (`SplitMix64`), so that the random test is reproducible.
struct Random(u64);

impl Random {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[low, high)`.
    fn uniform(&mut self, low: f64, high: f64) -> f64 {
        low + (high - low) * (self.next() >> 11) as f64 / (1_u64 << 53) as f64
    }

    /// A circle, a turned box or a triangle somewhere the 3-link arm reaches.
    fn obstacle(&mut self) -> Obstacle {
        let center = [self.uniform(-2.2, 2.2), self.uniform(-2.2, 2.2)];
        match self.next() % 3 {
            0 => circle(center[0], center[1], self.uniform(0.02, 0.3)),
            1 => Obstacle::Box {
                center,
                size: [self.uniform(0.005, 0.6), self.uniform(0.005, 0.6)],
                angle: self.uniform(0.0, PI),
            },
            _ => {
                // Vertices at three angles a third of a turn apart, jittered: a convex triangle.
                let turn = self.uniform(0.0, TAU);
                let vertices: Vec<[f64; 2]> = (0..3)
                    .map(|i| {
                        let angle = turn + TAU * f64::from(i) / 3.0 + self.uniform(-0.5, 0.5);
                        let radius = self.uniform(0.02, 0.3);
                        [
                            center[0] + radius * angle.cos(),
                            center[1] + radius * angle.sin(),
                        ]
                    })
                    .collect();
                polygon(&vertices)
            }
        }
    }
}

/// The module's guarantee: if the arm, at its true thickness, touches anything anywhere along a
/// motion (found by sampling 2000 configurations with a negligible margin), then the motion
/// check or the check of an end configuration reports a contact. Random motions of up to 1.5 rad
/// a joint among 5 random obstacles, random thickness and resolution, self-collision on or off;
/// the motion check also visits as many configurations as the spacing rule says.
#[test]
fn motion_checks_miss_no_collision_that_dense_sampling_finds() {
    let arm = PlanarArm::new([1.0, 0.8, 0.6]).unwrap();
    let levers = [2.4, 1.4, 0.6];
    let mut random = Random(20_240_611);
    let (mut touching, mut only_inside, mut clear) = (0, 0, 0);
    for case in 0..1000 {
        let obstacles: Vec<Obstacle> = (0..5).map(|_| random.obstacle()).collect();
        let thickness = random.uniform(0.0, 0.08);
        let resolution = random.uniform(0.01, 0.2);
        let self_collision = random.next().is_multiple_of(2);
        let checking =
            workspace(obstacles.clone(), thickness, resolution).with_self_collision(self_collision);
        let exact = workspace(obstacles, thickness, 1e-9).with_self_collision(self_collision);
        let from = Joints::from([0; 3].map(|_: i32| random.uniform(-PI, PI)));
        let to = from + Joints::from([0; 3].map(|_: i32| random.uniform(-1.5, 1.5)));

        let (hit, checked) = checking.motion_collision(&arm, &from, &to);
        let step = wrap_joints(&(to - from));
        let travel: f64 = (0..3).map(|i| step[i].abs() * levers[i]).sum();
        let intervals = (travel / resolution).ceil().max(1.0) as u32;
        match hit {
            None => assert_eq!(checked, intervals - 1, "case {case}"),
            Some(_) => assert!((1..intervals).contains(&checked), "case {case}"),
        }
        let ends = checking
            .collision(&arm, &from)
            .or(checking.collision(&arm, &to));
        let sampled = (0..=2000)
            .find_map(|s| exact.collision(&arm, &(from + step * (f64::from(s) / 2000.0))));
        if let Some(truth) = sampled {
            touching += 1;
            assert!(
                hit.is_some() || ends.is_some(),
                "case {case}: {truth} along {from:?} -> {to:?} missed (thickness {thickness}, \
                 resolution {resolution})"
            );
            if ends.is_none() {
                only_inside += 1;
            }
        } else if hit.is_none() && ends.is_none() {
            clear += 1;
        }
    }
    // Not vacuous: many motions touch something, many of them only between their ends, and many
    // are clear.
    assert!(
        touching > 300 && only_inside > 50 && clear > 200,
        "{touching} {only_inside} {clear}"
    );
}

/// A configuration with a NaN or infinite angle is never taken for free, and checking a motion
/// to or from one neither panics nor loops.
#[test]
fn non_finite_configurations_collide() {
    let arm = two_link();
    let empty = workspace(Vec::new(), 0.0, 0.05);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let q = Joints::from([bad, 0.0]);
        assert_eq!(empty.collision(&arm, &q), Some(Contact::NotFinite));
        let fine = Joints::from(STRETCHED);
        assert_eq!(
            empty.motion_collision(&arm, &q, &fine),
            (Some(Contact::NotFinite), 0)
        );
        assert_eq!(
            empty.motion_collision(&arm, &fine, &q),
            (Some(Contact::NotFinite), 0)
        );
    }
}
