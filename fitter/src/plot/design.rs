//! The plots of `flexfit design --plot DIR`: the largest stress and the largest
//! actuator force over the x, y plane of the comparison grid.

use super::{PlotError, heat_colour};
use crate::design::Design;
use plotters::prelude::*;

/// Per distinct (x, y) of `grid`, the largest of `value` over the poses there.
fn over_xy(grid: &[[f64; 6]], value: impl Fn(usize) -> f64) -> Vec<((f64, f64), f64)> {
    let mut out: Vec<((f64, f64), f64)> = vec![];
    for (i, p) in grid.iter().enumerate() {
        let v = value(i);
        match out.iter_mut().find(|(xy, _)| *xy == (p[0], p[1])) {
            Some((_, w)) => *w = w.max(v),
            None => out.push(((p[0], p[1]), v)),
        }
    }
    out
}

/// An SVG map of `points` (x, y in m; values in `unit` after multiplying by `scale`),
/// coloured from green (0) to red (the largest), each labelled.
fn map_svg(
    plot: &'static str,
    title: &str,
    points: &[((f64, f64), f64)],
    scale: f64,
) -> Result<String, PlotError> {
    let draw_err = |e: &dyn std::fmt::Display| PlotError::DrawDesign {
        plot,
        message: e.to_string(),
    };
    let lo_hi = |k: usize| {
        points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (xy, _)| {
                let v = if k == 0 { xy.0 } else { xy.1 } * 1e3;
                (lo.min(v), hi.max(v))
            })
    };
    let (x_lo, x_hi) = lo_hi(0);
    let (y_lo, y_hi) = lo_hi(1);
    let span = (x_hi - x_lo).max(y_hi - y_lo).max(1e-9);
    let pad = 0.2 * span;
    let top = points.iter().fold(0.0f64, |a, (_, v)| a.max(*v));
    let colour = |v: f64| heat_colour(v, top);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 800)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw_err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("{title} (max {:.4})", top * scale),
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
        chart
            .draw_series(
                points
                    .iter()
                    .map(|((x, y), v)| Circle::new((x * 1e3, y * 1e3), 12, colour(*v).filled())),
            )
            .map_err(|e| draw_err(&e))?;
        let font = ("sans-serif", 15).into_font();
        let offset = 0.04 * span;
        chart
            .draw_series(points.iter().map(|((x, y), v)| {
                Text::new(
                    format!("{:.4}", v * scale),
                    (x * 1e3 - offset, y * 1e3 - 1.2 * offset),
                    font.clone(),
                )
            }))
            .map_err(|e| draw_err(&e))?;
        root.present().map_err(|e| draw_err(&e))?;
    }
    Ok(svg)
}

/// The two maps of `d`: `design_stress.svg` (at every (x, y) of the grid the largest
/// von Mises stress over the members and the poses there, MPa) and
/// `design_actuator_force.svg` (the largest |force| over the arms and poses, N).
pub fn design_plots(d: &Design) -> Result<Vec<(String, String)>, PlotError> {
    let stress = over_xy(&d.grid, |i| d.stress.per_pose[i]);
    let force = over_xy(&d.grid, |i| {
        d.actuator_forces.per_pose[i]
            .iter()
            .fold(0.0f64, |a, f| a.max(f.abs()))
    });
    Ok(vec![
        (
            "design_stress.svg".to_owned(),
            map_svg(
                "largest stress",
                "largest von Mises stress over the xy plane [MPa]",
                &stress,
                1e-6,
            )?,
        ),
        (
            "design_actuator_force.svg".to_owned(),
            map_svg(
                "largest actuator force",
                "largest actuator force over the xy plane [N]",
                &force,
                1.0,
            )?,
        ),
    ])
}
