//! SVG plots: a hinge's pivot shift ε(θ) with its fit and the fit residual
//! (`flexfit fit --plot DIR`), a model's set-point error over the xy plane of the
//! workspace (`flexfit compare --plot DIR`), and a calibration's residuals, singular
//! values and estimates ([`calibration`], `flexfit calibrate --plot DIR`), and the
//! stress and actuator-force maps of `flexfit design --plot DIR` ([`design`]).
//!
//! The plots are for people, so they use µm, nm and degrees; the data behind them stay SI.

use crate::compare::{Comparison, ModelErrors};
use crate::hinge::fit::HingeFit;
use crate::hinge::sweep::Sweep;
use plotters::prelude::*;

pub mod calibration;
pub mod design;

/// Width and height of a plot, pixels.
pub const PLOT_SIZE: (u32, u32) = (1000, 1000);

/// Points at which the fitted polynomials are drawn, over the fitted range.
const CURVE_POINTS: usize = 401;

/// Colours of ε_x, ε_y, ε_z.
const COLOURS: [RGBColor; 3] = [
    RGBColor(200, 40, 40),
    RGBColor(30, 140, 50),
    RGBColor(40, 70, 200),
];

const NAMES: [&str; 3] = ["ε_x", "ε_y", "ε_z"];

/// Why a plot could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// plotters failed while drawing (should not happen with the SVG backend).
    #[error("drawing the plot of hinge '{hinge}': {message}")]
    Draw {
        /// Hinge type and axis.
        hinge: String,
        /// plotters' message.
        message: String,
    },
    /// plotters failed while drawing the comparison plot of a model.
    #[error("drawing the comparison plot of model '{model}': {message}")]
    DrawComparison {
        /// Model name.
        model: String,
        /// plotters' message.
        message: String,
    },
    /// plotters failed while drawing a plot of `flexfit design`.
    #[error("drawing the design plot of the {plot}: {message}")]
    DrawDesign {
        /// Which plot.
        plot: &'static str,
        /// plotters' message.
        message: String,
    },
    /// plotters failed while drawing a calibration plot.
    #[error("drawing the calibration plot of the {plot}: {message}")]
    DrawCalibration {
        /// Which plot.
        plot: &'static str,
        /// plotters' message.
        message: String,
    },
    /// A sweep has no fit of the same hinge (name and axis).
    #[error("no fit for the sweep of hinge '{name}' about {axis}")]
    MissingFit {
        /// Hinge type.
        name: String,
        /// Axis.
        axis: String,
    },
}

/// `lo..hi` widened by 5 % on each side, and to a unit span around the value if empty,
/// so that plotters gets a non-degenerate axis.
fn padded(lo: f64, hi: f64) -> std::ops::Range<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi - lo <= 1e-12 * hi.abs().max(lo.abs()) {
        let mid = if lo.is_finite() { lo } else { 0.0 };
        return (mid - 1.0)..(mid + 1.0);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad)..(hi + pad)
}

fn min_max(values: impl IntoIterator<Item = f64>) -> (f64, f64) {
    values
        .into_iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        })
}

/// The SVG document of one hinge: top panel ε components \[µm\] against θ \[°\], the sweep
/// samples as points and the fitted polynomials as lines; bottom panel the residual
/// fit − sample \[nm\] of each component at the samples.
pub fn hinge_svg(sweep: &Sweep, fit: &HingeFit) -> Result<String, PlotError> {
    let label = format!("{} about {}", fit.name, fit.axis);
    let draw_err = |e: &dyn std::fmt::Display| PlotError::Draw {
        hinge: label.clone(),
        message: e.to_string(),
    };
    let theta_deg: Vec<f64> = sweep.samples.iter().map(|s| s.theta.to_degrees()).collect();
    // ε in µm, residual in nm, per component
    let eps_um: [Vec<f64>; 3] =
        std::array::from_fn(|k| sweep.samples.iter().map(|s| s.eps[k] * 1e6).collect());
    let resid_nm: [Vec<f64>; 3] = std::array::from_fn(|k| {
        sweep
            .samples
            .iter()
            .map(|s| (fit.components[k].eval(s.theta) - s.eps[k]) * 1e9)
            .collect()
    });
    let (t0, t1) = fit.range;
    let curve: Vec<(f64, [f64; 3])> = (0..CURVE_POINTS)
        .map(|i| {
            let t = t0 + (t1 - t0) * i as f64 / (CURVE_POINTS - 1) as f64;
            (
                t.to_degrees(),
                std::array::from_fn(|k| fit.components[k].eval(t) * 1e6),
            )
        })
        .collect();

    let x_range = {
        let (lo, hi) = min_max(
            theta_deg
                .iter()
                .copied()
                .chain([t0.to_degrees(), t1.to_degrees()]),
        );
        padded(lo, hi)
    };
    let eps_range = {
        let (lo, hi) = min_max(
            eps_um
                .iter()
                .flatten()
                .copied()
                .chain(curve.iter().flat_map(|(_, e)| *e)),
        );
        let r = padded(lo, hi);
        // headroom above the data for the legend
        r.start..(r.end + 0.3 * (r.end - r.start))
    };
    let resid_range = {
        // symmetric about 0, so that the sign of the residual reads at a glance
        let m = resid_nm
            .iter()
            .flatten()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        // 1.4: headroom above the data for the legend
        let m = if m > 0.0 && m.is_finite() {
            1.4 * m
        } else {
            1.0
        };
        -m..m
    };

    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, PLOT_SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw_err(&e))?;
        let (top, bottom) = root.split_vertically(PLOT_SIZE.1 * 11 / 20);

        let mut chart = ChartBuilder::on(&top)
            .caption(
                format!("hinge '{}' about {}: pivot shift ε(θ)", fit.name, fit.axis),
                ("sans-serif", 24),
            )
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .build_cartesian_2d(x_range.clone(), eps_range)
            .map_err(|e| draw_err(&e))?;
        chart
            .configure_mesh()
            .x_desc("θ [°]")
            .y_desc("ε [µm]")
            .draw()
            .map_err(|e| draw_err(&e))?;
        for k in 0..3 {
            let colour = COLOURS[k];
            let c = &fit.components[k];
            chart
                .draw_series(LineSeries::new(
                    curve.iter().map(|(t, e)| (*t, e[k])),
                    colour.stroke_width(2),
                ))
                .map_err(|e| draw_err(&e))?
                .label(format!("{} fit, degree {}", NAMES[k], c.degree))
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2))
                });
            chart
                .draw_series(
                    theta_deg
                        .iter()
                        .zip(&eps_um[k])
                        .map(|(&t, &e)| Circle::new((t, e), 3, colour.filled())),
                )
                .map_err(|e| draw_err(&e))?
                .label(format!("{} samples", NAMES[k]))
                .legend(move |(x, y)| Circle::new((x + 10, y), 3, colour.filled()));
        }
        legend(&mut chart, SeriesLabelPosition::UpperMiddle).map_err(|e| draw_err(&e))?;

        let mut chart = ChartBuilder::on(&bottom)
            .caption(
                format!("residual fit − sample, max {:.3} nm", fit.max_error * 1e9),
                ("sans-serif", 20),
            )
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .build_cartesian_2d(x_range, resid_range)
            .map_err(|e| draw_err(&e))?;
        chart
            .configure_mesh()
            .x_desc("θ [°]")
            .y_desc("residual [nm]")
            .draw()
            .map_err(|e| draw_err(&e))?;
        for k in 0..3 {
            let colour = COLOURS[k];
            let points = || theta_deg.iter().copied().zip(resid_nm[k].iter().copied());
            chart
                .draw_series(LineSeries::new(points(), colour.stroke_width(1)))
                .map_err(|e| draw_err(&e))?
                .label(NAMES[k])
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2))
                });
            chart
                .draw_series(points().map(|p| Circle::new(p, 2, colour.filled())))
                .map_err(|e| draw_err(&e))?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperMiddle).map_err(|e| draw_err(&e))?;
        root.present().map_err(|e| draw_err(&e))?;
    }
    Ok(svg)
}

/// The file name of a hinge's plot, `<name>_<axis>.svg`, with every character other than
/// ASCII letters, digits, `-`, `_` and `.` replaced by `_` so that a hinge name can never
/// leave the directory.
pub fn plot_file_name(name: &str, axis: &str) -> String {
    let clean = |s: &str| -> String {
        s.chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                    c
                } else {
                    '_'
                }
            })
            .collect()
    };
    format!("{}_{}.svg", clean(name), clean(axis))
}

/// One plot per hinge ([`hinge_svg`]): its file name (`<name>_<axis>.svg`) and SVG text,
/// in the order of `sweeps`.
pub fn hinge_plots(
    sweeps: &[Sweep],
    fits: &[HingeFit],
) -> Result<Vec<(String, String)>, PlotError> {
    sweeps
        .iter()
        .map(|s| {
            let fit = fits
                .iter()
                .find(|f| f.name == s.name && f.axis == s.axis)
                .ok_or_else(|| PlotError::MissingFit {
                    name: s.name.clone(),
                    axis: s.axis.clone(),
                })?;
            Ok((plot_file_name(&s.name, &s.axis), hinge_svg(s, fit)?))
        })
        .collect()
}

/// The largest set-point error (m) over the arms and over the poses of `kind` at each
/// distinct (x, y) of the grid, as ((x, y) in m, error).
fn errors_over_xy(
    c: &Comparison,
    m: &ModelErrors,
    kind: crate::compare::PoseKind,
) -> Vec<((f64, f64), f64)> {
    let mut out: Vec<((f64, f64), f64)> = vec![];
    for (i, p) in c.poses.iter().enumerate() {
        if c.kinds[i] != kind {
            continue;
        }
        let Some(e) = m.per_pose[i] else { continue };
        let worst = e.iter().fold(0.0f64, |a, v| a.max(*v));
        match out.iter_mut().find(|(xy, _)| *xy == (p[0], p[1])) {
            Some((_, v)) => *v = v.max(worst),
            None => out.push(((p[0], p[1]), worst)),
        }
    }
    out
}

/// SVG of one model's worst set-point error over the xy plane: at every (x, y) of the
/// comparison grid the largest |r_model − r_reference| over the arms and over the poses
/// there (z, a, b, c), for pure translations (circles, left) and poses with rotations
/// (triangles, right), labelled in µm; the colour goes from green (0) to red (the
/// model's largest error).
pub fn compare_svg(c: &Comparison, m: &ModelErrors) -> Result<String, PlotError> {
    use crate::compare::PoseKind;
    let draw_err = |e: &dyn std::fmt::Display| PlotError::DrawComparison {
        model: m.model.clone(),
        message: e.to_string(),
    };
    let translations = errors_over_xy(c, m, PoseKind::Translation);
    let rotations = errors_over_xy(c, m, PoseKind::Rotation);
    let (x_lo, x_hi) = min_max(c.poses.iter().map(|p| p[0] * 1e3));
    let (y_lo, y_hi) = min_max(c.poses.iter().map(|p| p[1] * 1e3));
    let span = (x_hi - x_lo).max(y_hi - y_lo).max(1e-9);
    let pad = 0.2 * span;
    let top = translations
        .iter()
        .chain(&rotations)
        .fold(0.0f64, |a, (_, v)| a.max(*v));
    let colour = |v: f64| heat_colour(v, top);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 800)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw_err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "{}: worst set-point error over the xy plane [µm] (max {:.4} µm)",
                    m.model,
                    top * 1e6
                ),
                ("sans-serif", 22),
            )
            .margin(20)
            .x_label_area_size(50)
            .y_label_area_size(60)
            .build_cartesian_2d(x_lo - pad..x_hi + pad, y_lo - pad..y_hi + pad)
            .map_err(|e| draw_err(&e))?;
        chart
            .configure_mesh()
            .x_desc("x [mm]")
            .y_desc("y [mm]")
            .draw()
            .map_err(|e| draw_err(&e))?;
        let offset = 0.04 * span;
        let label = |v: f64| format!("{:.4}", v * 1e6);
        chart
            .draw_series(translations.iter().map(|((x, y), v)| {
                Circle::new((x * 1e3 - offset, y * 1e3), 9, colour(*v).filled())
            }))
            .map_err(|e| draw_err(&e))?
            .label("pure translations (x, y, z)")
            .legend(|(x, y)| Circle::new((x, y), 6, RGBColor(90, 90, 90).filled()));
        chart
            .draw_series(rotations.iter().map(|((x, y), v)| {
                TriangleMarker::new((x * 1e3 + offset, y * 1e3), 11, colour(*v).filled())
            }))
            .map_err(|e| draw_err(&e))?
            .label("with rotations (a, b, c)")
            .legend(|(x, y)| TriangleMarker::new((x, y), 8, RGBColor(90, 90, 90).filled()));
        let font = ("sans-serif", 15).into_font();
        for (pts, dx) in [(&translations, -offset), (&rotations, offset)] {
            chart
                .draw_series(pts.iter().map(|((x, y), v)| {
                    Text::new(
                        label(*v),
                        (x * 1e3 + dx - 0.6 * offset, y * 1e3 - 0.9 * offset),
                        font.clone(),
                    )
                }))
                .map_err(|e| draw_err(&e))?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight).map_err(|e| draw_err(&e))?;
        root.present().map_err(|e| draw_err(&e))?;
    }
    Ok(svg)
}

/// One [`compare_svg`] per model of `c`: its file name (`compare_<model>.svg`) and SVG
/// text, in the order of the models.
pub fn compare_plots(c: &Comparison) -> Result<Vec<(String, String)>, PlotError> {
    c.models
        .iter()
        .map(|m| {
            Ok((
                format!("compare_{}.svg", m.model.replace(['/', '\\', ' '], "_")),
                compare_svg(c, m)?,
            ))
        })
        .collect()
}

/// The chart's legend at `position`, on a white, outlined box.
fn legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| e.to_string())
}

/// The colour of a value `v` on a map whose largest value is `top`: green at 0 to red
/// at `top` (shared by the error maps and the design maps).
pub(crate) fn heat_colour(v: f64, top: f64) -> RGBColor {
    let t = if top > 0.0 {
        (v / top).clamp(0.0, 1.0)
    } else {
        0.0
    };
    RGBColor((40.0 + 200.0 * t) as u8, (170.0 - 130.0 * t) as u8, 60)
}
