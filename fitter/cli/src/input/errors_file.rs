//! ERRORS.toml: geometric errors to inject into a simulation (every key optional, SI
//! units).

use crate::error::CliError;
use crate::model::read_bounded;
use flexfit_fitter::calibration::GeometricErrors;
use flexfit_reference::geometry::Location;
use std::path::Path;

/// Reads ERRORS.toml: an unknown key, a wrong type or a non-finite value is an error
/// naming the file, line:column and key.
pub fn read_errors(path: &Path) -> Result<GeometricErrors, CliError> {
    let file = path.display();
    let bytes = read_bounded(path, "errors file")?;
    let text = flexfit_reference::input::utf8(bytes).map_err(|at| {
        CliError::fail(format!(
            "{file}:{at}: the errors file is not UTF-8 text (the first invalid byte)"
        ))
    })?;
    let p: GeometricErrors = toml::from_str(&text).map_err(|e| {
        let at = e
            .span()
            .map(|s| format!(":{}", Location::of_offset(&text, s.start)))
            .unwrap_or_default();
        CliError::fail(format!(
            "{file}{at}: {} (keys: dz, dl1, dl2, dphiz1, dphiz2, mount_rx, mount_ry; SI units)",
            e.message().trim()
        ))
    })?;
    let scalars = [
        ("dl1", p.dl1),
        ("dl2", p.dl2),
        ("dphiz1", p.dphiz1),
        ("dphiz2", p.dphiz2),
    ];
    for (key, v) in scalars {
        if !v.is_finite() {
            return Err(CliError::fail(format!("{file}: {key} = {v} is not finite")));
        }
    }
    for (key, a) in [
        ("dz", p.dz),
        ("mount_rx", p.mount_rx),
        ("mount_ry", p.mount_ry),
    ] {
        if let Some(i) = a.iter().position(|v| !v.is_finite()) {
            return Err(CliError::fail(format!(
                "{file}: {key}[{}] = {} is not finite",
                i + 1,
                a[i]
            )));
        }
    }
    Ok(p)
}
