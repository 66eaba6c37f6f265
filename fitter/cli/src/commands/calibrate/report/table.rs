//! The calibration report as the printed table: units, combinations as text and the
//! residual lines (µm and µrad; the JSON keeps SI).

use super::Report;
use crate::output;
use flexfit_fitter::calibration::procedure::{HUBER_K, HeldOut, OUTLIER_SIGMAS};
use flexfit_fitter::calibration::setup::SetupKind;
use flexfit_fitter::calibration::{ErrorId, ErrorKind, ErrorStats, Selection, ZcStats};
use std::fmt::Write as _;

/// (unit label, factor from SI) of a parameter in the printed tables.
pub fn unit(id: ErrorId) -> (&'static str, f64) {
    match id.kind() {
        ErrorKind::Dz | ErrorKind::Length => ("µm", 1e6),
        ErrorKind::Angle | ErrorKind::Mount | ErrorKind::SetupRotation => ("µrad", 1e6),
        ErrorKind::SetupShift | ErrorKind::Backlash => ("µm", 1e6),
        ErrorKind::Scale => ("ppm", 1e6),
    }
}

/// A mirror motion [x, y, z, a, b, c] (m, rad) as text in µm and µrad, `decimals` each.
pub fn motion_text(m: &[f64; 6], decimals: usize) -> String {
    let v = m.map(|x| format!("{:.*}", decimals, x * 1e6));
    format!(
        "x, y, z by {}, {}, {} µm; a, b, c by {}, {}, {} µrad",
        v[0], v[1], v[2], v[3], v[4], v[5]
    )
}

/// A combination as text, components in units of each parameter's expected error.
pub fn combination_text(parameters: &[(String, f64)], selection: &Selection) -> String {
    let mut s = String::new();
    for (name, c) in parameters {
        let expected = selection
            .0
            .iter()
            .find(|id| &id.name() == name)
            .map_or(1.0, |id| id.expected());
        let r = c / expected;
        if r.abs() < 0.05 {
            continue;
        }
        let _ = write!(
            s,
            " {}{:.2}·{name}",
            if r < 0.0 { "−" } else { "+" },
            r.abs()
        );
    }
    s.trim_start().to_string()
}

/// "LABEL: RMS x, y … µm, a, b … µrad; max …" of `s`, plus z, c with a third sensor.
fn residual_lines(o: &mut String, label: &str, s: &ErrorStats) {
    let rms = |a: usize| (0.5 * (s.rms[a].powi(2) + s.rms[a + 1].powi(2))).sqrt();
    let _ = writeln!(
        o,
        "{label}: RMS x, y {:.4} µm, a, b {:.4} µrad; max x, y {:.4} µm, a, b {:.4} µrad",
        rms(0) * 1e6,
        rms(2) * 1e6,
        s.max[0].max(s.max[1]) * 1e6,
        s.max[2].max(s.max[3]) * 1e6
    );
    if let Some(z) = s.zc {
        let _ = writeln!(
            o,
            "  z, c: RMS {:.4} µm, {:.4} µrad; max {:.4} µm, {:.4} µrad",
            z.rms[0] * 1e6,
            z.rms[1] * 1e6,
            z.max[0] * 1e6,
            z.max[1] * 1e6
        );
    }
}

impl output::Report for Report<'_> {
    fn table(&self) -> String {
        let (oc, cal, ctx, kind) = (
            self.outcome,
            &self.outcome.calibration,
            &self.context,
            self.kind,
        );
        let (chosen, dec, t, dof) = (oc.chosen, &oc.decomposition, oc.t, oc.dof);
        let method = &self.rank_selection.method;
        let mut o = String::new();
        let equations = kind.rows() * ctx.lines.len();
        let _ = writeln!(
            o,
            "calibration of the {} model of {} from {} ({} poses, {} equations: {} of the {} set-up), parameters: {}",
            ctx.model_name,
            ctx.geometry,
            ctx.file,
            ctx.lines.len(),
            equations,
            kind.coordinates().join(", "),
            kind.name(),
            self.selection
                .0
                .iter()
                .map(|id| id.name())
                .collect::<Vec<_>>()
                .join(", ")
        );
        let _ = writeln!(o, "model: {}", self.model.description);
        let r = &ctx.readings;
        if r.averaged_rows > 0 {
            let _ = writeln!(
                o,
                "readings: {} rows; {} of them averaged into {} poses (at most {} readings a pose, grouped by {}), each weighted by its number of readings{}",
                r.rows,
                r.averaged_rows,
                r.averaged_poses,
                r.max_per_pose,
                r.grouped_by,
                r.within_noise_scale.map_or(String::new(), |s| format!(
                    "; their spread at rest is {s:.3} × the [measurement] noise ({:.0} degrees of freedom)",
                    r.within_dof
                ))
            );
        }
        let _ = writeln!(
            o,
            "\nweights (chosen to minimise the condition number of W Φ D):"
        );
        let six = kind == SetupKind::SixDof;
        let _ = writeln!(
            o,
            "  {} rows: {:.4} rad/m ({} rows: 1)",
            if six { "x, y, z" } else { "x, y" },
            cal.weights.translation,
            if six { "a, b, c" } else { "a, b" }
        );
        for (k, w) in &cal.weights.kinds {
            let _ = writeln!(o, "  column {k:?}: {w:.4}");
        }
        let obs = &oc.observability;
        let _ = writeln!(
            o,
            "condition number {:.2}; observability O1 (Borm–Menq) {:.4e}, O3 (σmin/σmax) {:.4e}, O4 (σmin²/σmax) {:.4e}",
            dec.condition_number(),
            obs.o1,
            obs.o3,
            obs.o4
        );
        let _ = writeln!(o, "\nsingular values of W Φ D:");
        for (j, s) in dec.s.iter().enumerate() {
            let _ = writeln!(
                o,
                "  σ{:<2} {:>12.5e}  (σ/σ1 {:.3e}){}",
                j + 1,
                s,
                s / dec.s[0],
                if j < chosen { "" } else { "  dropped" }
            );
        }
        let _ = writeln!(
            o,
            "\nsmall singular values: combination (in units of each parameter's expected error) and the mirror motion at the neutral set-points when applied at 10 × that size:"
        );
        for c in &oc.small {
            let _ = write!(
                o,
                "  σ{}: {}",
                c.index,
                combination_text(&c.parameters, self.selection)
            );
            if let Some(m) = c.motion {
                let _ = write!(o, "\n       moves {}", motion_text(&m, 2));
            }
            o.push('\n');
        }
        for a in self.findings.alias_texts() {
            let _ = writeln!(o, "  alias: {a}");
        }
        let _ = writeln!(
            o,
            "\nerror norm against the number of singular values kept (RMS of W ε; held out: {method}):"
        );
        let _ = writeln!(
            o,
            "  {:>4} {:>14} {:>14} {:>14} {:>14}",
            "kept", "fit [µrad]", "held out [µrad]", "max xy [µm]", "max ab [µrad]"
        );
        for p in &oc.points {
            let _ = writeln!(
                o,
                "  {:>4} {:>14.4} {:>14.4} {:>14.4} {:>14.4}{}",
                p.kept,
                p.fit_norm * 1e6,
                p.check_norm * 1e6,
                p.check.max[0].max(p.check.max[1]) * 1e6,
                p.check.max[2].max(p.check.max[3]) * 1e6,
                if p.kept == chosen { "  <- chosen" } else { "" }
            );
        }
        for s in &oc.skipped {
            let _ = writeln!(o, "  {:>4} skipped: {}", s.kept, s.error);
        }
        let _ = writeln!(
            o,
            "rank {chosen} {} (numerical rank {})",
            if ctx.forced_rank {
                "as given by --rank".to_string()
            } else if oc.held_out == HeldOut::None {
                "the numerical rank (too few poses to leave one out)".to_string()
            } else {
                format!("chosen by {method}: the fewest within 1 % of the smallest held-out norm")
            },
            oc.numerical_rank
        );
        let _ = writeln!(
            o,
            "\niterations (errors before each update; mean / max of |ε|):"
        );
        let _ = write!(
            o,
            "  {:>4} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}",
            "it", "x [µm]", "", "y [µm]", "", "a [µrad]", "", "b [µrad]", ""
        );
        if six {
            let _ = write!(
                o,
                " {:>10} {:>10} {:>10} {:>10}",
                "z [µm]", "", "c [µrad]", ""
            );
        }
        o.push('\n');
        let row = |o: &mut String, mean: &[f64; 4], max: &[f64; 4], zc: Option<ZcStats>| {
            for k in 0..4 {
                let _ = write!(o, " {:>10.4} {:>10.4}", mean[k] * 1e6, max[k] * 1e6);
            }
            if let Some(z) = zc {
                for k in 0..2 {
                    let _ = write!(o, " {:>10.4} {:>10.4}", z.mean[k] * 1e6, z.max[k] * 1e6);
                }
            }
            o.push('\n');
        };
        for (i, it) in cal.iterations.iter().enumerate() {
            let _ = write!(o, "  {:>4}", i + 1);
            row(&mut o, &it.mean, &it.max, it.zc);
        }
        let fit = &oc.fit_stats;
        let _ = write!(o, "  {:>4}", "end");
        row(&mut o, &fit.mean, &fit.max, fit.zc);
        let _ = writeln!(
            o,
            "{} after {} iterations",
            if cal.converged {
                "converged"
            } else {
                "NOT converged"
            },
            cal.iterations.len()
        );
        let _ = writeln!(o, "\nparameter updates per iteration:");
        let _ = write!(o, "  {:>12}", "parameter");
        for i in 0..cal.iterations.len() {
            let _ = write!(o, " {:>12}", format!("it {}", i + 1));
        }
        o.push('\n');
        for id in &self.selection.0 {
            let (u, f) = unit(*id);
            let _ = write!(o, "  {:>12}", format!("{} [{u}]", id.name()));
            for it in &cal.iterations {
                let _ = write!(o, " {:>12.5}", id.get(&it.update) * f);
            }
            o.push('\n');
        }
        let _ = writeln!(
            o,
            "\nestimate (σ̂ = {:.4} µrad weighted RMS residual, {:.2} × the set-up's noise model; std from the {chosen} kept SVD components; 95 % intervals with Student's t, {dof:.1} dof, t = {t:.3}):",
            cal.sigma * 1e6,
            cal.noise_scale
        );
        let _ = writeln!(
            o,
            "  {:>16} {:>14} {:>12} {:>30}",
            "parameter", "estimate", "std", "95 % interval"
        );
        for id in &self.selection.0 {
            let (u, f) = unit(*id);
            let (v, s) = (id.get(&cal.estimate), id.get(&cal.std));
            let interval = match &oc.interval {
                Some(i) => format!("[{:.4}, {:.4}]", id.get(&i.low) * f, id.get(&i.high) * f),
                None => "-".into(),
            };
            let _ = writeln!(
                o,
                "  {:>16} {:>14.4} {:>12.4} {:>30}",
                format!("{} [{u}]", id.name()),
                v * f,
                s * f,
                interval
            );
        }
        for n in &self.notes {
            let _ = writeln!(o, "note: {n}");
        }
        residual_lines(&mut o, "\nresidual on the calibration poses", fit);
        residual_lines(&mut o, &format!("held out ({method})"), &oc.held_stats);
        for l in self.findings.repeatability_lines() {
            let _ = writeln!(o, "{l}");
        }
        if let (Some(r), Some(j)) = (&oc.robust, &self.robust) {
            let _ = writeln!(
                o,
                "\nrobust (Huber, k = {HUBER_K}) reweighting: {} iterations, robust σ of W ε {:.4} µrad",
                r.iterations,
                r.scale * 1e6
            );
            if j.flagged.is_empty() {
                let _ = writeln!(o, "  no row beyond {OUTLIER_SIGMAS} robust σ");
            }
            for f in &j.flagged {
                let _ = writeln!(
                    o,
                    "  outlier: {}: line {}: {:.1} robust σ, weight {:.3}",
                    ctx.file, f.line, f.standardized, f.weight
                );
            }
        }
        for w in self.warning_lines() {
            let _ = writeln!(o, "\n{w}");
        }
        if let Some((b, a)) = &oc.validation {
            let _ = writeln!(
                o,
                "\nvalidation on {}:",
                ctx.validate.clone().unwrap_or_default()
            );
            let _ = writeln!(
                o,
                "  {:>8} {:>12} {:>12} {:>12} {:>12} {:>12} {:>12} {:>12} {:>12}",
                "",
                "mean x [µm]",
                "max x [µm]",
                "mean y [µm]",
                "max y [µm]",
                "mean a [µrad]",
                "max a [µrad]",
                "mean b [µrad]",
                "max b [µrad]"
            );
            for (name, s) in [("before", b), ("after", a)] {
                let _ = write!(o, "  {name:>8}");
                for k in 0..4 {
                    let _ = write!(o, " {:>12.4} {:>12.4}", s.mean[k] * 1e6, s.max[k] * 1e6);
                }
                o.push('\n');
            }
        }
        if let Some(out) = &ctx.out {
            let _ = writeln!(o, "\nwrote the calibrated geometry to {out}");
        }
        let _ = writeln!(o, "\ntime: {:.3} s", oc.seconds);
        o
    }
}
