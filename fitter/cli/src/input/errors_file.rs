//! ERRORS.toml: geometric errors to inject into a simulation (every key optional, SI
//! units): the manipulator's (`dz`, `mount_rx`, `mount_ry`, the actuators' lost motion
//! `backlash`) and the set-up's (`dl1`, `dl2`, `dphiz1`, `dphiz2`, the PSD scale errors
//! `psd1_scale`, `psd2_scale`, the set-up frame `setup_x` … `setup_rz`).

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
            "{file}{at}: {} (keys: dz, dl1, dl2, dphiz1, dphiz2, mount_rx, mount_ry, psd1_scale, psd2_scale, setup_x, setup_y, setup_rx, setup_ry, setup_rz, backlash; SI units)",
            e.message().trim()
        ))
    })?;
    let scalars = [
        ("dl1", p.dl1),
        ("dl2", p.dl2),
        ("dphiz1", p.dphiz1),
        ("dphiz2", p.dphiz2),
        ("setup_x", p.setup_x),
        ("setup_y", p.setup_y),
        ("setup_rx", p.setup_rx),
        ("setup_ry", p.setup_ry),
        ("setup_rz", p.setup_rz),
    ];
    for (key, v) in scalars {
        if !v.is_finite() {
            return Err(CliError::fail(format!("{file}: {key} = {v} is not finite")));
        }
    }
    for (key, a) in [
        ("dz", &p.dz[..]),
        ("mount_rx", &p.mount_rx[..]),
        ("mount_ry", &p.mount_ry[..]),
        ("backlash", &p.backlash[..]),
        ("psd1_scale", &p.psd1_scale[..]),
        ("psd2_scale", &p.psd2_scale[..]),
    ] {
        if let Some(i) = a.iter().position(|v| !v.is_finite()) {
            return Err(CliError::fail(format!(
                "{file}: {key}[{}] = {} is not finite",
                i + 1,
                a[i]
            )));
        }
    }
    // a scale of −100 % or less would turn the reading over or off
    for (key, a) in [("psd1_scale", p.psd1_scale), ("psd2_scale", p.psd2_scale)] {
        if let Some(k) = a.iter().position(|v| *v <= -1.0) {
            return Err(CliError::fail(format!(
                "{file}: {key}[{}] = {} must be greater than −1 (the reading is (1 + s) × the offset)",
                k + 1,
                a[k]
            )));
        }
    }
    Ok(p)
}
