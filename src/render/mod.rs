//! Pictures, as SVG: an arm's end-effector paths over its workspace with the arm drawn along
//! them (among obstacles, if any), and the uncertainty figure (joint noise pushed through forward kinematics, with the
//! covariance ellipse and the metric's unit ball); for spatial arms, top and side views of
//! their paths among 3-D obstacles (feature `spatial`).

#[cfg(feature = "spatial")]
mod spatial;

use std::path::{Path, PathBuf};

use nalgebra::Matrix2;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::collision::{Outline, Workspace};
use crate::kinematics::Pose;
#[cfg(feature = "spatial")]
pub use spatial::{SpatialTrace, spatial_extent, spatial_figure};

/// Why a picture could not be drawn.
#[derive(Debug, thiserror::Error)]
#[error("cannot draw {file}: {source}")]
pub struct RenderError {
    /// The file being drawn.
    pub file: PathBuf,
    /// What went wrong (an I/O or drawing error).
    #[source]
    pub source: Box<dyn std::error::Error + Send + Sync>,
}

/// One planner's path to draw.
#[derive(Clone, Debug)]
pub struct Trace {
    /// Legend text.
    pub label: String,
    /// Line colour `(r, g, b)`.
    pub colour: (u8, u8, u8),
    /// The end-effector poses along the path.
    pub poses: Vec<Pose>,
    /// The arm (base, joints, end effector) at a few points along the path.
    pub arms: Vec<Vec<[f64; 2]>>,
}

type Chart<'a> = ChartContext<
    'a,
    SVGBackend<'a>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// Draws `traces` over the workspace of an arm of reach `reach`: one panel with every
/// end-effector path (start ●, goal ■), then one panel per trace with the arm drawn at its
/// sampled points, light to dark from start to goal.
///
/// # Errors
///
/// [`RenderError`] when the file cannot be written.
pub fn paths_figure(
    file: &Path,
    title: &str,
    reach: f64,
    traces: &[Trace],
) -> Result<(), RenderError> {
    let fail = failure(file);
    let panels = 1 + traces.len();
    let columns = panels.min(2);
    let rows = panels.div_ceil(columns);
    let size = (520 * columns as u32, 520 * rows as u32 + 40);
    let (root, body) = titled_canvas(file, size, title)?;
    let areas = body.split_evenly((rows, columns));
    let extent = reach * 1.1;
    draw_panel(&areas[0], "end-effector paths", extent, reach, |chart| {
        for trace in traces {
            let colour = rgb(trace.colour);
            chart
                .draw_series(LineSeries::new(
                    trace.poses.iter().map(|p| (p.x, p.y)),
                    colour.stroke_width(2),
                ))?
                .label(trace.label.as_str())
                .legend(legend_line(colour, 2));
            ends(chart, &trace.poses, colour)?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
        Ok(())
    })
    .map_err(fail)?;
    for (trace, area) in traces.iter().zip(&areas[1..]) {
        let colour = rgb(trace.colour);
        draw_panel(area, &trace.label, extent, reach, |chart| {
            draw_arms(chart, trace, colour)
        })
        .map_err(fail)?;
    }
    root.present().map_err(|e| fail(e.into()))
}

/// Draws `trace` among the obstacles of `workspace` (grey), over the workspace of an arm of
/// reach `reach`: the arm at the trace's sampled points, light to dark from start to goal, and
/// the end-effector path (start ●, goal ■). Without a path (`trace.poses` empty) it draws the
/// obstacles and `trace.arms` alone, such as the arm at the start and goal.
///
/// # Errors
///
/// [`RenderError`] when the file cannot be written.
pub fn workspace_figure(
    file: &Path,
    title: &str,
    reach: f64,
    workspace: &Workspace,
    trace: &Trace,
) -> Result<(), RenderError> {
    let fail = failure(file);
    let (root, body) = titled_canvas(file, (640, 680), title)?;
    draw_panel(&body, &trace.label, reach * 1.1, reach, |chart| {
        let grey = RGBColor(150, 150, 150);
        for outline in workspace.outlines() {
            match outline {
                Outline::Disc(centre, radius) => {
                    chart.draw_series(std::iter::once(Polygon::new(
                        circle(centre, radius).collect::<Vec<_>>(),
                        grey.filled(),
                    )))?;
                }
                Outline::Polygon(vertices) => {
                    chart.draw_series(std::iter::once(Polygon::new(
                        vertices.iter().map(|v| (v[0], v[1])).collect::<Vec<_>>(),
                        grey.filled(),
                    )))?;
                }
            }
        }
        draw_arms(chart, trace, rgb(trace.colour))
    })
    .map_err(fail)?;
    root.present().map_err(|e| fail(e.into()))
}

/// The arms of `trace`, light to dark, then its path in `colour` with its ends.
fn draw_arms(
    chart: &mut Chart<'_>,
    trace: &Trace,
    colour: RGBColor,
) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let count = trace.arms.len().max(2) as f64;
    for (i, arm) in trace.arms.iter().enumerate() {
        let shade = 0.25 + 0.75 * i as f64 / (count - 1.0);
        chart.draw_series(LineSeries::new(
            arm.iter().map(|p| (p[0], p[1])),
            BLACK.mix(shade).stroke_width(2),
        ))?;
        chart.draw_series(
            arm.iter()
                .map(|p| Circle::new((p[0], p[1]), 3, BLACK.mix(shade).filled())),
        )?;
    }
    chart.draw_series(LineSeries::new(
        trace.poses.iter().map(|p| (p.x, p.y)),
        colour.stroke_width(3),
    ))?;
    ends(chart, &trace.poses, colour)
}

/// A drawing area of an SVG file.
type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// A white SVG canvas of `size` with `title` across its top: the canvas, and the area under the
/// title.
fn titled_canvas<'a>(
    file: &'a Path,
    size: (u32, u32),
    title: &str,
) -> Result<(Area<'a>, Area<'a>), RenderError> {
    let fail = failure(file);
    let root = SVGBackend::new(file, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(e.into()))?;
    let (header, body) = root.split_vertically(40);
    header
        .titled(title, ("sans-serif", 22))
        .map_err(|e| fail(e.into()))?;
    Ok((root, body))
}

/// A square panel of side `2·extent` around the base with the reach circle, drawn by `draw`.
fn draw_panel(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    caption: &str,
    extent: f64,
    reach: f64,
    draw: impl FnOnce(&mut Chart<'_>) -> Result<(), Box<dyn std::error::Error + Send + Sync>>,
) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(40)
        .build_cartesian_2d(-extent..extent, -extent..extent)?;
    chart.configure_mesh().light_line_style(WHITE).draw()?;
    chart.draw_series(LineSeries::new(circle([0.0, 0.0], reach), BLACK.mix(0.3)))?;
    chart.draw_series(std::iter::once(Circle::new((0.0, 0.0), 5, BLACK.filled())))?;
    draw(&mut chart)
}

/// Start (●) and goal (■) markers of a path.
fn ends(
    chart: &mut Chart<'_>,
    poses: &[Pose],
    colour: RGBColor,
) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    if let (Some(first), Some(last)) = (poses.first(), poses.last()) {
        chart.draw_series(std::iter::once(Circle::new(
            (first.x, first.y),
            6,
            colour.filled(),
        )))?;
        let s = 0.04 * (last.x.abs() + last.y.abs()).max(1.0);
        chart.draw_series(std::iter::once(Rectangle::new(
            [(last.x - s, last.y - s), (last.x + s, last.y + s)],
            colour.filled(),
        )))?;
    }
    Ok(())
}

/// Points of the circle of `radius` around `centre`.
fn circle(centre: [f64; 2], radius: f64) -> impl Iterator<Item = (f64, f64)> + use<> {
    ellipse(centre, &Matrix2::from_diagonal_element(radius * radius))
}

/// Points of the ellipse `{x : (x − c)ᵀ S⁻¹ (x − c) = 1}` for a symmetric positive definite `S`
/// (its semi-axes are the square roots of `S`'s eigenvalues, along its eigenvectors).
pub fn ellipse(centre: [f64; 2], shape: &Matrix2<f64>) -> impl Iterator<Item = (f64, f64)> + use<> {
    let eigen = shape.symmetric_eigen();
    let (v, l) = (
        eigen.eigenvectors,
        eigen.eigenvalues.map(|e| e.max(0.0).sqrt()),
    );
    (0..=96).map(move |i| {
        let t = f64::from(i) * std::f64::consts::TAU / 96.0;
        let (u0, u1) = (l[0] * t.cos(), l[1] * t.sin());
        (
            centre[0] + v[(0, 0)] * u0 + v[(0, 1)] * u1,
            centre[1] + v[(1, 0)] * u0 + v[(1, 1)] * u1,
        )
    })
}

/// What the uncertainty figure shows.
#[derive(Clone, Debug)]
pub struct UncertaintyFigure {
    /// The arm at the configuration (base to end effector).
    pub arm: Vec<[f64; 2]>,
    /// End-effector positions of joint samples.
    pub samples: Vec<[f64; 2]>,
    /// The 2 × 2 position block of the push-forward covariance `JΣJᵀ` (scaled like the samples).
    pub covariance: Matrix2<f64>,
    /// The shape matrix of the metric's unit ball in the plane, at the same scale.
    pub metric_ball: Matrix2<f64>,
    /// Half the side of the square drawn around the end effector.
    pub extent: f64,
}

/// Draws the uncertainty figure: the arm, the end-effector samples, the 1σ ellipse of the
/// push-forward covariance (red) and the metric's unit ball (blue), in a square around the end
/// effector, with the whole arm in a second panel.
///
/// # Errors
///
/// [`RenderError`] when the file cannot be written.
pub fn uncertainty_figure(
    file: &Path,
    title: &str,
    figure: &UncertaintyFigure,
) -> Result<(), RenderError> {
    let fail = failure(file);
    let (root, body) = titled_canvas(file, (1040, 560), title)?;
    let areas = body.split_evenly((1, 2));
    let end = figure.arm.last().copied().unwrap_or([0.0, 0.0]);
    let reach: f64 = figure
        .arm
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum();
    let draw = |area: &DrawingArea<SVGBackend<'_>, Shift>,
                caption: &str,
                centre: [f64; 2],
                extent: f64,
                point: u32|
     -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        let mut chart = ChartBuilder::on(area)
            .caption(caption, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(50)
            .build_cartesian_2d(
                centre[0] - extent..centre[0] + extent,
                centre[1] - extent..centre[1] + extent,
            )?;
        chart.configure_mesh().light_line_style(WHITE).draw()?;
        chart.draw_series(
            figure
                .samples
                .iter()
                .map(|p| Circle::new((p[0], p[1]), point, BLACK.mix(0.12).filled())),
        )?;
        chart.draw_series(LineSeries::new(
            figure.arm.iter().map(|p| (p[0], p[1])),
            BLACK.stroke_width(3),
        ))?;
        chart
            .draw_series(LineSeries::new(
                ellipse(end, &figure.covariance),
                RED.stroke_width(3),
            ))?
            .label("1σ ellipse of JΣJᵀ (where joint noise puts the end effector)")
            .legend(legend_line(RED, 3));
        chart
            .draw_series(LineSeries::new(
                ellipse(end, &figure.metric_ball),
                BLUE.stroke_width(3),
            ))?
            .label("unit ball of M (task motions of equal covariant cost)")
            .legend(legend_line(BLUE, 3));
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
        Ok(())
    };
    draw(&areas[0], "the arm", [0.0, 0.0], reach * 1.1, 1).map_err(fail)?;
    draw(&areas[1], "around the end effector", end, figure.extent, 2).map_err(fail)?;
    root.present().map_err(|e| fail(e.into()))
}

/// What turns an error while drawing `file` into a [`RenderError`].
fn failure(
    file: &Path,
) -> impl Fn(Box<dyn std::error::Error + Send + Sync>) -> RenderError + Copy + '_ {
    move |source| RenderError {
        file: file.to_path_buf(),
        source,
    }
}

fn rgb((r, g, b): (u8, u8, u8)) -> RGBColor {
    RGBColor(r, g, b)
}

/// The colours of a chart's series, in turn.
const PALETTE: [RGBColor; 8] = [
    RGBColor(200, 30, 30),
    RGBColor(30, 80, 200),
    RGBColor(230, 150, 0),
    RGBColor(40, 150, 60),
    RGBColor(120, 60, 170),
    RGBColor(90, 90, 90),
    RGBColor(0, 160, 170),
    RGBColor(200, 90, 150),
];

/// A legend entry's sample: a short line in the series' colour and width.
fn legend_line(colour: RGBColor, width: u32) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(width))
}

/// One line of a [`line_chart`]: its legend text and one value per category.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Values, one per category; NaN leaves a gap.
    pub values: Vec<f64>,
}

/// Draws `series` against the categories `categories` (evenly spaced on the x axis), with a
/// logarithmic y axis when `log_y`.
///
/// # Errors
///
/// [`RenderError`] when the file cannot be written.
pub fn line_chart(
    file: &Path,
    title: &str,
    (x_label, y_label): (&str, &str),
    categories: &[String],
    series: &[Series],
    log_y: bool,
) -> Result<(), RenderError> {
    let fail = failure(file);
    let values = series
        .iter()
        .flat_map(|s| s.values.iter().copied())
        .filter(|v| v.is_finite());
    let (low, high) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
        (l.min(v), h.max(v))
    });
    let (low, high) = if low.is_finite() {
        (low, high)
    } else {
        (0.0, 1.0)
    };
    let root = SVGBackend::new(file, (760, 480)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(e.into()))?;
    let draw = || -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        let x_range = -0.2..(categories.len().max(1) as f64 - 0.8);
        let labels = |x: &f64| {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 {
                categories.get(i as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        };
        let mut builder = ChartBuilder::on(&root);
        builder
            .caption(title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(70);
        macro_rules! finish {
            ($chart:expr) => {{
                let mut chart = $chart;
                chart
                    .configure_mesh()
                    .x_desc(x_label)
                    .y_desc(y_label)
                    .x_labels(categories.len().max(2))
                    .x_label_formatter(&labels)
                    .draw()?;
                for (i, line) in series.iter().enumerate() {
                    let colour = PALETTE[i % PALETTE.len()];
                    let points: Vec<(f64, f64)> = line
                        .values
                        .iter()
                        .enumerate()
                        .filter(|(_, v)| v.is_finite())
                        .map(|(j, &v)| (j as f64, v))
                        .collect();
                    chart
                        .draw_series(LineSeries::new(points.clone(), colour.stroke_width(2)))?
                        .label(line.label.as_str())
                        .legend(legend_line(colour, 2));
                    chart.draw_series(
                        points
                            .into_iter()
                            .map(|p| Circle::new(p, 4, colour.filled())),
                    )?;
                }
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .draw()?;
            }};
        }
        if log_y {
            let range = (low * 0.8).max(f64::MIN_POSITIVE)..high * 1.25;
            finish!(builder.build_cartesian_2d(x_range, range.log_scale())?);
        } else {
            finish!(builder.build_cartesian_2d(x_range, 0.0..high * 1.1)?);
        }
        Ok(())
    };
    draw().map_err(fail)?;
    root.present().map_err(|e| fail(e.into()))
}

/// One group of points of a [`scatter_figure`]: its legend text, colour, the points and the 2 × 2
/// covariance whose 1σ ellipse is drawn around their mean.
#[derive(Clone, Debug)]
pub struct Cloud {
    /// Legend text.
    pub label: String,
    /// Colour `(r, g, b)`.
    pub colour: (u8, u8, u8),
    /// The points.
    pub points: Vec<[f64; 2]>,
    /// The covariance of the ellipse.
    pub covariance: Matrix2<f64>,
}

/// Draws point clouds with their 1σ ellipses, in a square of half-side `extent` around the
/// origin.
///
/// # Errors
///
/// [`RenderError`] when the file cannot be written.
pub fn scatter_figure(
    file: &Path,
    title: &str,
    (x_label, y_label): (&str, &str),
    extent: f64,
    clouds: &[Cloud],
) -> Result<(), RenderError> {
    let fail = failure(file);
    let root = SVGBackend::new(file, (640, 640)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(e.into()))?;
    let draw = || -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(-extent..extent, -extent..extent)?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .light_line_style(WHITE)
            .draw()?;
        for cloud in clouds {
            let colour = rgb(cloud.colour);
            chart.draw_series(
                cloud
                    .points
                    .iter()
                    .map(|p| Circle::new((p[0], p[1]), 1, colour.mix(0.25).filled())),
            )?;
        }
        for cloud in clouds {
            let colour = rgb(cloud.colour);
            let n = cloud.points.len().max(1) as f64;
            let mean = cloud
                .points
                .iter()
                .fold([0.0, 0.0], |m, p| [m[0] + p[0] / n, m[1] + p[1] / n]);
            chart
                .draw_series(LineSeries::new(
                    ellipse(mean, &cloud.covariance),
                    colour.stroke_width(3),
                ))?
                .label(cloud.label.as_str())
                .legend(legend_line(colour, 3));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
        Ok(())
    };
    draw().map_err(fail)?;
    root.present().map_err(|e| fail(e.into()))
}

/// The curves of one planner in a [`step_chart`]: its legend text and one curve per run, each a
/// list of `(x, y)` points in increasing `x`.
#[derive(Clone, Debug)]
pub struct Curves {
    /// Legend text.
    pub label: String,
    /// The curves: each drawn as a staircase that keeps its value until the next point.
    pub runs: Vec<Vec<(f64, f64)>>,
}

/// Draws staircase curves (an anytime planner's cost against time: each value holds until the
/// next) on a logarithmic x axis, one colour per planner. Points with a non-finite or
/// non-positive `x` or a non-finite `y` are left out.
///
/// # Errors
///
/// [`RenderError`] when the file cannot be written.
pub fn step_chart(
    file: &Path,
    title: &str,
    (x_label, y_label): (&str, &str),
    planners: &[Curves],
) -> Result<(), RenderError> {
    let fail = failure(file);
    let usable = |&(x, y): &(f64, f64)| x.is_finite() && x > 0.0 && y.is_finite();
    let points = || {
        planners
            .iter()
            .flat_map(|p| p.runs.iter().flatten().copied())
            .filter(usable)
    };
    let (x_low, x_high) = points().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), (x, _)| {
        (l.min(x), h.max(x))
    });
    let (y_low, y_high) = points().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), (_, y)| {
        (l.min(y), h.max(y))
    });
    let (x_low, x_high) = if x_low.is_finite() {
        (x_low / 1.5, x_high * 1.5)
    } else {
        (1e-6, 1.0)
    };
    let (y_low, y_high) = if y_low.is_finite() {
        let pad = ((y_high - y_low) * 0.05).max(1e-3 * y_high.abs().max(1.0));
        (y_low - pad, y_high + pad)
    } else {
        (0.0, 1.0)
    };
    let root = SVGBackend::new(file, (760, 480)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(e.into()))?;
    let draw = || -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d((x_low..x_high).log_scale(), y_low..y_high)?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .draw()?;
        for (i, planner) in planners.iter().enumerate() {
            let colour = PALETTE[i % PALETTE.len()];
            for (run, curve) in planner.runs.iter().enumerate() {
                let kept: Vec<(f64, f64)> = curve.iter().copied().filter(usable).collect();
                let mut stairs = Vec::with_capacity(2 * kept.len());
                for (k, &(x, y)) in kept.iter().enumerate() {
                    stairs.push((x, y));
                    let next = kept.get(k + 1).map_or(x, |p| p.0);
                    stairs.push((next, y));
                }
                let series = chart.draw_series(LineSeries::new(stairs, colour.stroke_width(2)))?;
                if run == 0 {
                    series
                        .label(planner.label.as_str())
                        .legend(legend_line(colour, 2));
                }
                chart.draw_series(kept.into_iter().map(|p| Circle::new(p, 3, colour.filled())))?;
            }
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
        Ok(())
    };
    draw().map_err(fail)?;
    root.present().map_err(|e| fail(e.into()))
}

/// Draws a box plot per group (label and values): the box from the first to the third quartile
/// with the median, whiskers to the smallest and largest values, on a logarithmic y axis when
/// every value is positive and they span more than a factor of 20. Non-finite values are left
/// out; a group without values gets no box.
///
/// # Errors
///
/// [`RenderError`] when the file cannot be written.
pub fn box_plot(
    file: &Path,
    title: &str,
    y_label: &str,
    groups: &[(String, Vec<f64>)],
) -> Result<(), RenderError> {
    let fail = failure(file);
    let boxes: Vec<Option<[f64; 5]>> = groups
        .iter()
        .map(|(_, values)| {
            let mut sorted: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
            sorted.sort_by(f64::total_cmp);
            let at = |q: f64| {
                let position = q * (sorted.len() - 1) as f64;
                let (low, high) = (position.floor() as usize, position.ceil() as usize);
                sorted[low] + (sorted[high] - sorted[low]) * (position - low as f64)
            };
            (!sorted.is_empty()).then(|| [0.0, 0.25, 0.5, 0.75, 1.0].map(at))
        })
        .collect();
    let (low, high) = boxes
        .iter()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), b| {
            (l.min(b[0]), h.max(b[4]))
        });
    let (low, high) = if low.is_finite() {
        (low, high)
    } else {
        (0.0, 1.0)
    };
    let log = low > 0.0 && high / low > 20.0;
    let labels: Vec<String> = groups.iter().map(|(label, _)| label.clone()).collect();
    let root =
        SVGBackend::new(file, (120 * labels.len().max(4) as u32 + 120, 480)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(e.into()))?;
    let label_of = |x: &f64| {
        let index = x.round();
        if (x - index).abs() < 1e-9 && index >= 0.0 {
            labels.get(index as usize).cloned().unwrap_or_default()
        } else {
            String::new()
        }
    };
    let x_range = -0.6..(labels.len() as f64 - 0.4);
    let colour = RGBColor(30, 80, 200);
    let draw = |root: &DrawingArea<SVGBackend<'_>, Shift>| -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        let mut builder = ChartBuilder::on(root);
        builder
            .caption(title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(70);
        // The two axes have different types, so one body serves both.
        macro_rules! boxes {
            ($y:expr) => {{
                let mut chart = builder.build_cartesian_2d(x_range.clone(), $y)?;
                chart
                    .configure_mesh()
                    .y_desc(y_label)
                    .x_labels(labels.len().max(1) * 2 + 1)
                    .x_label_formatter(&label_of)
                    .disable_x_mesh()
                    .light_line_style(WHITE)
                    .draw()?;
                for (index, quartiles) in boxes.iter().enumerate() {
                    let Some([min, q1, median, q3, max]) = *quartiles else { continue };
                    let x = index as f64;
                    let (left, right) = (x - 0.25, x + 0.25);
                    chart.draw_series(std::iter::once(Rectangle::new(
                        [(left, q1), (right, q3)],
                        colour.stroke_width(2),
                    )))?;
                    for segment in [
                        [(left, median), (right, median)],
                        [(x, q3), (x, max)],
                        [(x, q1), (x, min)],
                        [(x - 0.1, max), (x + 0.1, max)],
                        [(x - 0.1, min), (x + 0.1, min)],
                    ] {
                        chart.draw_series(std::iter::once(PathElement::new(segment, colour.stroke_width(2))))?;
                    }
                }
            }};
        }
        if log {
            boxes!(((low / 1.5)..(high * 1.5)).log_scale());
        } else {
            let pad = 0.05 * (high - low).max(1e-12);
            boxes!((low - pad).min(0.0)..(high + pad));
        }
        Ok(())
    };
    draw(&root).map_err(&fail)?;
    root.present().map_err(|e| fail(e.into()))
}
