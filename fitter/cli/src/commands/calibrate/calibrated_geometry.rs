//! The calibrated geometry file: the nominal one with the estimate applied, comments
//! and layout kept.

use crate::error::CliError;
use crate::model::read_bounded;
use crate::output::write_atomic;
use flexfit_fitter::calibration::GeometricErrors;
use flexfit_reference::geometry::Geometry;
use flexfit_reference::geometry::GeometryFile;
use std::path::Path;

/// Writes the geometry file of `g` with the estimate applied: `dz`, `mount_rx`,
/// `mount_ry` added to each `[[arms]]` entry, Δl1, Δl2, Δφz1, Δφz2 to `[measurement]`'s
/// l1, l2, phi_z1, phi_z2; the rest of the file (comments, layout) is kept. (Exact for a
/// file with zero mounting rotations; otherwise the rotations compose to first order.)
pub fn write_calibrated(
    g: &GeometryFile,
    estimate: &GeometricErrors,
    out: &Path,
    measurements: &Path,
    inputs: &[&Path],
) -> Result<(), CliError> {
    let file = g.path.display();
    let bytes = read_bounded(&g.path, "geometry file")?;
    let text =
        String::from_utf8(bytes).map_err(|_| CliError::fail(format!("{file}: not valid UTF-8")))?;
    let mut doc: toml_edit::DocumentMut = text
        .parse()
        .map_err(|e| CliError::fail(format!("{file}: malformed TOML: {e}")))?;
    fn set(table: &mut dyn toml_edit::TableLike, key: &str, v: f64) {
        match table.get_mut(key).and_then(|i| i.as_value_mut()) {
            Some(old) => {
                let decor = old.decor().clone();
                *old = toml_edit::Value::from(v);
                *old.decor_mut() = decor;
            }
            None => {
                table.insert(key, toml_edit::value(v));
            }
        }
    }
    let spec = g.geometry.spec();
    {
        let arms = doc
            .get_mut("arms")
            .and_then(|a| a.as_array_of_tables_mut())
            .ok_or_else(|| {
                CliError::fail(format!("{file}: no [[arms]] array of tables to update"))
            })?;
        for (i, t) in arms.iter_mut().enumerate().take(6) {
            let a = &spec.arms[i];
            set(t, "dz", a.dz + estimate.dz[i]);
            set(t, "mount_rx", a.mount_rx + estimate.mount_rx[i]);
            set(t, "mount_ry", a.mount_ry + estimate.mount_ry[i]);
        }
    }
    if let Some(m) = spec.measurement {
        let t = doc
            .get_mut("measurement")
            .and_then(|t| t.as_table_like_mut())
            .ok_or_else(|| CliError::fail(format!("{file}: no [measurement] table to update")))?;
        set(t, "l1", m.l1 + estimate.dl1);
        set(t, "l2", m.l2 + estimate.dl2);
        set(t, "phi_z1", m.phi_z1 + estimate.dphiz1);
        set(t, "phi_z2", m.phi_z2 + estimate.dphiz2);
    }
    let header = format!(
        "# Calibrated by `flexfit calibrate {}` from {file}: dz, mount_rx, mount_ry of\n\
         # [[arms]] and l1, l2, phi_z1, phi_z2 of [measurement] carry the estimate.\n",
        measurements.display()
    );
    let new_text = format!("{header}{doc}");
    let name = out.display().to_string();
    Geometry::from_str(&new_text, &name)
        .map_err(|e| CliError::fail(format!("the calibrated geometry does not validate: {e}")))?;
    write_atomic(out, new_text.as_bytes(), "--out", inputs)
}
