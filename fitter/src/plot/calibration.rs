//! SVG plots of a calibration (`flexfit calibrate --plot DIR`): the residual of every
//! pose before and after calibration, the singular values with the chosen rank (the
//! paper's Figure 8), and each estimate with its 95 % interval. Labelled in µm and
//! µrad; the data stay SI.

use super::{PlotError, min_max, padded};
use crate::calibration::procedure::Outcome;
use crate::calibration::setup::SetupKind;
use plotters::prelude::*;

/// Colours of the residual before and after calibration.
const BEFORE: RGBColor = RGBColor(200, 40, 40);
const AFTER: RGBColor = RGBColor(40, 70, 200);

/// One estimated parameter as the estimates plot shows it.
#[derive(Debug, Clone, PartialEq)]
pub struct EstimateBar {
    /// Its name (`dz[1]`, `dl1`, …).
    pub name: String,
    /// The estimate, SI units.
    pub estimate: f64,
    /// The 95 % interval of its true value, SI units; `None` without one.
    pub interval: Option<[f64; 2]>,
    /// Its expected error (SI units), by which it is normalised.
    pub expected: f64,
    /// The unit of its printed value (`µm`, `µrad`, …) and the factor from SI to it.
    pub unit: (&'static str, f64),
}

/// What the calibration plots show.
#[derive(Debug, Clone)]
pub struct CalibrationPlots<'a> {
    /// The set-up: the residual's layout (x, y, a, b and with six DOF z, c per pose).
    pub kind: SetupKind,
    /// The residual measured − predicted of every pose before calibration (the nominal
    /// model), m and rad.
    pub before: &'a [f64],
    /// The same after calibration.
    pub after: &'a [f64],
    /// The procedure's outcome: singular values, chosen rank, the rank scan.
    pub outcome: &'a Outcome,
    /// The estimates with their intervals, in the selection's order.
    pub estimates: &'a [EstimateBar],
}

fn draw_err(plot: &'static str) -> impl Fn(&dyn std::fmt::Display) -> PlotError {
    move |e| PlotError::DrawCalibration {
        plot,
        message: e.to_string(),
    }
}

/// The three plots of a calibration: `(file name, SVG text)` of `residuals.svg`,
/// `singular_values.svg` and `estimates.svg`.
pub fn calibration_plots(p: &CalibrationPlots) -> Result<Vec<(String, String)>, PlotError> {
    Ok(vec![
        ("residuals.svg".to_string(), residuals_svg(p)?),
        (
            "singular_values.svg".to_string(),
            singular_values_svg(p.outcome)?,
        ),
        ("estimates.svg".to_string(), estimates_svg(p.estimates)?),
    ])
}

/// The residual of every pose against its number: one row of panels per measured
/// coordinate (x, y, a, b, and z, c with six DOF), before calibration on the left and
/// after on the right, each with its own scale (µm for x, y, z, µrad for a, b, c), one
/// circle per pose.
pub fn residuals_svg(p: &CalibrationPlots) -> Result<String, PlotError> {
    let err = draw_err("residuals");
    let m = p.kind.rows();
    let names = p.kind.coordinates();
    let n = p.before.len() / m;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1200, 260 * m as u32)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let root = root
            .titled(
                "residual measured − predicted of every pose, before and after calibration",
                ("sans-serif", 22),
            )
            .map_err(|e| err(&e))?;
        let panels = root.split_evenly((m, 2));
        for (k, name) in names.iter().enumerate() {
            let (unit, factor) = if p.kind.is_translation(k) {
                ("µm", 1e6)
            } else {
                ("µrad", 1e6)
            };
            for (side, (residual, colour, when)) in
                [(p.before, BEFORE, "before"), (p.after, AFTER, "after")]
                    .into_iter()
                    .enumerate()
            {
                let values: Vec<f64> = (0..n).map(|i| residual[m * i + k] * factor).collect();
                let (lo, hi) = min_max(values.iter().copied().chain([0.0]));
                let mut chart = ChartBuilder::on(&panels[2 * k + side])
                    .caption(format!("{name} {when} [{unit}]"), ("sans-serif", 17))
                    .margin(12)
                    .x_label_area_size(35)
                    .y_label_area_size(70)
                    .build_cartesian_2d(0.5..n as f64 + 0.5, padded(lo, hi))
                    .map_err(|e| err(&e))?;
                chart
                    .configure_mesh()
                    .x_desc("pose")
                    .y_desc(format!("{name} [{unit}]"))
                    .draw()
                    .map_err(|e| err(&e))?;
                chart
                    .draw_series(
                        values
                            .iter()
                            .enumerate()
                            .map(|(i, v)| Circle::new(((i + 1) as f64, *v), 4, colour.filled())),
                    )
                    .map_err(|e| err(&e))?;
            }
        }
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}

/// The singular values σ_j of W Φ D at the estimate on a log scale (the kept ones
/// filled, the dropped ones open, the chosen rank a dashed line), and below the
/// held-out error norm of the calibration keeping k singular values (the paper's
/// Figure 8), one circle per value.
pub fn singular_values_svg(o: &Outcome) -> Result<String, PlotError> {
    let err = draw_err("singular values");
    let s = &o.decomposition.s;
    let d = s.len();
    let held: Vec<(usize, f64)> = o
        .points
        .iter()
        .filter(|p| p.check_norm.is_finite() && p.check_norm > 0.0)
        .map(|p| (p.kept, p.check_norm))
        .collect();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 900)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let (top, bottom) = root.split_vertically(450);
        let log_range = |v: &mut dyn Iterator<Item = f64>| {
            let (lo, hi) = min_max(v.filter(|x| *x > 0.0));
            if lo.is_finite() && hi.is_finite() {
                (lo / 2.0)..(hi * 2.0)
            } else {
                1e-3..1.0
            }
        };
        let x_range = 0.5..d as f64 + 0.5;
        let mut chart = ChartBuilder::on(&top)
            .caption(
                format!(
                    "singular values of W Φ D (chosen rank {}, numerical rank {})",
                    o.chosen, o.numerical_rank
                ),
                ("sans-serif", 20),
            )
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(80)
            .build_cartesian_2d(
                x_range.clone(),
                log_range(&mut s.iter().copied()).log_scale(),
            )
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("j")
            .y_desc("σ_j (weighted units)")
            .x_labels(d.clamp(2, 30))
            .y_label_formatter(&|v| format!("{v:.1e}"))
            .draw()
            .map_err(|e| err(&e))?;
        let (y_lo, y_hi) = min_max(s.iter().copied().filter(|v| *v > 0.0));
        let at = o.chosen as f64 + 0.5;
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(at, y_lo / 2.0), (at, y_hi * 2.0)],
                BLACK.stroke_width(1),
            )))
            .map_err(|e| err(&e))?;
        chart
            .draw_series(
                s.iter()
                    .enumerate()
                    .filter(|(_, v)| **v > 0.0)
                    .map(|(j, v)| {
                        let style = if j < o.chosen {
                            AFTER.filled()
                        } else {
                            AFTER.stroke_width(2)
                        };
                        Circle::new(((j + 1) as f64, *v), 6, style)
                    }),
            )
            .map_err(|e| err(&e))?;
        chart
            .draw_series(std::iter::once(Text::new(
                format!("kept: {}", o.chosen),
                (at, y_hi * 1.5),
                ("sans-serif", 15).into_font(),
            )))
            .map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(&bottom)
            .caption(
                format!(
                    "held-out error ‖W ε‖ keeping k singular values ({})",
                    match o.held_out {
                        crate::calibration::procedure::HeldOut::Validation => "validation poses",
                        crate::calibration::procedure::HeldOut::LeaveOneOut => "leave-one-out",
                        crate::calibration::procedure::HeldOut::None => "no poses to hold out",
                    }
                ),
                ("sans-serif", 20),
            )
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(80)
            .build_cartesian_2d(
                x_range,
                log_range(&mut held.iter().map(|h| h.1)).log_scale(),
            )
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("k, singular values kept")
            .y_desc("‖W ε‖ (rad)")
            .x_labels(d.clamp(2, 30))
            .y_label_formatter(&|v| format!("{v:.1e}"))
            .draw()
            .map_err(|e| err(&e))?;
        chart
            .draw_series(LineSeries::new(
                held.iter().map(|(k, v)| (*k as f64, *v)),
                BEFORE.stroke_width(1),
            ))
            .map_err(|e| err(&e))?;
        chart
            .draw_series(held.iter().map(|(k, v)| {
                let style = if *k == o.chosen {
                    BEFORE.filled()
                } else {
                    BEFORE.stroke_width(2)
                };
                Circle::new((*k as f64, *v), 6, style)
            }))
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}

/// Each estimate in units of its expected error, one circle per parameter, with its 95 %
/// interval as an error bar (parameters of different units on one scale) and its value
/// in its own unit written beside it.
pub fn estimates_svg(bars: &[EstimateBar]) -> Result<String, PlotError> {
    let err = draw_err("estimates");
    let d = bars.len();
    let scaled = |v: f64, b: &EstimateBar| v / b.expected;
    let (lo, hi) = min_max(bars.iter().flat_map(|b| {
        let iv = b.interval.unwrap_or([b.estimate; 2]);
        [
            scaled(b.estimate, b),
            scaled(iv[0], b),
            scaled(iv[1], b),
            0.0,
        ]
    }));
    let names: Vec<String> = bars.iter().map(|b| b.name.clone()).collect();
    let mut svg = String::new();
    {
        let root =
            SVGBackend::with_string(&mut svg, ((120 * d as u32).max(600), 700)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "estimates with their 95 % intervals, in units of each parameter's expected error",
                ("sans-serif", 20),
            )
            .margin(20)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(-0.5..d as f64 - 0.5, padded(lo, hi))
            .map_err(|e| err(&e))?;
        let label = |x: &f64| {
            let k = x.round();
            if (x - k).abs() < 1e-6 && k >= 0.0 {
                names.get(k as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        };
        chart
            .configure_mesh()
            .x_desc("parameter")
            .y_desc("estimate / expected error")
            .x_labels(d + 1)
            .x_label_formatter(&label)
            .draw()
            .map_err(|e| err(&e))?;
        for (j, b) in bars.iter().enumerate() {
            let x = j as f64;
            if let Some([l, h]) = b.interval {
                let (l, h) = (scaled(l, b), scaled(h, b));
                let cap = 0.12;
                chart
                    .draw_series([
                        PathElement::new(vec![(x, l), (x, h)], BLACK.stroke_width(2)),
                        PathElement::new(vec![(x - cap, l), (x + cap, l)], BLACK.stroke_width(2)),
                        PathElement::new(vec![(x - cap, h), (x + cap, h)], BLACK.stroke_width(2)),
                    ])
                    .map_err(|e| err(&e))?;
            }
            let (unit, factor) = b.unit;
            let text = match b.interval {
                Some([l, h]) => format!(
                    "{:.4} [{:.4}, {:.4}] {unit}",
                    b.estimate * factor,
                    l * factor,
                    h * factor
                ),
                None => format!("{:.4} {unit}", b.estimate * factor),
            };
            chart
                .draw_series([Circle::new((x, scaled(b.estimate, b)), 6, AFTER.filled())])
                .map_err(|e| err(&e))?;
            chart
                .draw_series([Text::new(
                    text,
                    (x + 0.05, scaled(b.estimate, b)),
                    ("sans-serif", 12).into_font(),
                )])
                .map_err(|e| err(&e))?;
        }
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}
