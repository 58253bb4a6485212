//! Spatial arms drawn in two views: from above (x, y) and from the side (x, z).

use std::path::Path;

use plotters::prelude::*;

use super::{RenderError, failure, legend_line, rgb, titled_canvas};
use crate::collision::{Solid, SpatialWorkspace};
use crate::kinematics::Joints;
use crate::kinematics::spatial::SpatialArm;
use crate::lattice::Se3Lattice;

/// One planner's path of a spatial arm to draw.
#[derive(Clone, Debug)]
pub struct SpatialTrace {
    /// Legend text.
    pub label: String,
    /// Line colour `(r, g, b)`.
    pub colour: (u8, u8, u8),
    /// The end effector's positions along the path.
    pub path: Vec<[f64; 3]>,
    /// The arm (base, joints, end effector) at a few points along the path.
    pub arms: Vec<Vec<[f64; 3]>>,
}

/// The longest joint step between two drawn points of a path, radians (or metres): short
/// enough that the drawn end-effector path is the one the arm executes.
const DRAWN_STEP: f64 = 0.05;

impl SpatialTrace {
    /// The trace of the joint path `joints` of `arm`: the end effector along the straight
    /// joint motions between the configurations (as the arm executes them, not the straight
    /// task-space segments), and the arm at the first, middle and last configurations.
    pub fn of_motion<const N: usize>(
        arm: &SpatialArm<N>,
        joints: &[Joints<N>],
        label: impl Into<String>,
        colour: (u8, u8, u8),
    ) -> Self {
        let point = |v: nalgebra::Vector3<f64>| [v.x, v.y, v.z];
        let mut path = Vec::new();
        for pair in joints.windows(2) {
            let step = arm.step(&pair[0], &pair[1]);
            let pieces = (step.amax() / DRAWN_STEP).ceil().max(1.0) as usize;
            for k in 0..pieces {
                let q = arm.wrapped(&pair[0]) + step * (k as f64 / pieces as f64);
                path.push(point(arm.pose(&q).translation.vector));
            }
        }
        path.extend(joints.last().map(|q| point(arm.pose(q).translation.vector)));
        let last = joints.len().saturating_sub(1);
        let mut sampled = vec![0, last / 2, last];
        sampled.dedup();
        let arms = sampled
            .iter()
            .filter_map(|&i| joints.get(i))
            .map(|q| {
                let mut points = vec![[0.0; 3]];
                points.extend(arm.joint_positions(q).into_iter().map(point));
                points
            })
            .collect();
        Self {
            label: label.into(),
            colour,
            path,
            arms,
        }
    }
}

/// The box a figure of plans on `lattice` shows: the lattice with a margin, the base, and room
/// above for the arm.
pub fn spatial_extent(lattice: &Se3Lattice) -> [[f64; 2]; 3] {
    let (min, max) = lattice.bounds();
    [
        [min[0].min(0.0) - 0.1, max[0] + 0.2],
        [min[1] - 0.2, max[1] + 0.2],
        [0.0_f64.min(min[2]) - 0.05, (max[2] + 0.4).max(1.0)],
    ]
}

/// The coordinates a view shows: (x, y) from above, (x, z) from the side.
const VIEWS: [(&str, usize, usize); 2] =
    [("from above (x, y)", 0, 1), ("from the side (x, z)", 0, 2)];

/// Draws `traces` among the obstacles of `workspace` (grey outlines) in a top and a side view
/// of the box `extent` (`[min, max]` per axis): every end-effector path (start ●, goal ▲) and,
/// for each trace, the arm at its sampled poses, light to dark from start to goal.
///
/// # Errors
///
/// [`RenderError`] when the file cannot be written.
pub fn spatial_figure(
    file: &Path,
    title: &str,
    extent: [[f64; 2]; 3],
    workspace: &SpatialWorkspace,
    traces: &[SpatialTrace],
) -> Result<(), RenderError> {
    let fail = failure(file);
    let (root, body) = titled_canvas(file, (1200, 600), title)?;
    let areas = body.split_evenly((1, 2));
    for ((caption, u, v), area) in VIEWS.into_iter().zip(&areas) {
        draw_view(area, caption, extent, (u, v), workspace, traces).map_err(fail)?;
    }
    root.present().map_err(|e| fail(e.into()))
}

fn draw_view(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    caption: &str,
    extent: [[f64; 2]; 3],
    (u, v): (usize, usize),
    workspace: &SpatialWorkspace,
    traces: &[SpatialTrace],
) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(40)
        .build_cartesian_2d(extent[u][0]..extent[u][1], extent[v][0]..extent[v][1])?;
    chart.configure_mesh().light_line_style(WHITE).draw()?;
    let grey = RGBColor(140, 140, 140);
    let project = |p: &[f64; 3]| (p[u], p[v]);
    for solid in workspace.obstacles() {
        for outline in outlines(solid) {
            chart.draw_series(std::iter::once(PathElement::new(
                outline.iter().map(project).collect::<Vec<_>>(),
                grey.stroke_width(2),
            )))?;
        }
    }
    for trace in traces {
        let colour = rgb(trace.colour);
        let count = trace.arms.len().max(2) as f64;
        for (i, arm) in trace.arms.iter().enumerate() {
            let shade = 0.2 + 0.6 * i as f64 / (count - 1.0);
            chart.draw_series(LineSeries::new(
                arm.iter().map(project),
                colour.mix(shade).stroke_width(2),
            ))?;
        }
        chart
            .draw_series(LineSeries::new(
                trace.path.iter().map(project),
                colour.stroke_width(3),
            ))?
            .label(trace.label.as_str())
            .legend(legend_line(colour, 3));
        if let (Some(first), Some(last)) = (trace.path.first(), trace.path.last()) {
            chart.draw_series(std::iter::once(Circle::new(
                project(first),
                6,
                colour.filled(),
            )))?;
            chart.draw_series(std::iter::once(TriangleMarker::new(
                project(last),
                8,
                colour.filled(),
            )))?;
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// Polylines that outline a solid in any projection: a box's 12 edges, three great circles of
/// a sphere, a capsule's axis with circles at its ends.
fn outlines(solid: &Solid) -> Vec<Vec<[f64; 3]>> {
    let ring = |centre: [f64; 3], radius: f64, plane: usize| -> Vec<[f64; 3]> {
        (0..=48)
            .map(|k| {
                let angle = std::f64::consts::TAU * f64::from(k) / 48.0;
                let (a, b) = (radius * angle.cos(), radius * angle.sin());
                let mut point = centre;
                let (i, j) = [(0, 1), (0, 2), (1, 2)][plane];
                point[i] += a;
                point[j] += b;
                point
            })
            .collect()
    };
    match solid {
        Solid::Box { pose, half_extents } => {
            let corner = |signs: [f64; 3]| {
                let local = nalgebra::Point3::new(
                    signs[0] * half_extents[0],
                    signs[1] * half_extents[1],
                    signs[2] * half_extents[2],
                );
                let world = pose * local;
                [world.x, world.y, world.z]
            };
            let mut edges = Vec::new();
            for axis in 0..3 {
                for a in [-1.0, 1.0] {
                    for b in [-1.0, 1.0] {
                        let mut from = [0.0; 3];
                        let (i, j) = [(1, 2), (0, 2), (0, 1)][axis];
                        from[i] = a;
                        from[j] = b;
                        let mut to = from;
                        from[axis] = -1.0;
                        to[axis] = 1.0;
                        edges.push(vec![corner(from), corner(to)]);
                    }
                }
            }
            edges
        }
        Solid::Sphere { centre, radius } => {
            (0..3).map(|plane| ring(*centre, *radius, plane)).collect()
        }
        Solid::Capsule { a, b, radius } => {
            let mut lines = vec![vec![*a, *b]];
            for end in [a, b] {
                lines.extend((0..3).map(|plane| ring(*end, *radius, plane)));
            }
            lines
        }
    }
}
