//! The geometric errors a calibration estimates, and which of them it estimates.

use super::CalibrationError;
use super::setup::Setup;
use flexfit_kinematics::Manipulator;
use flexfit_reference::geometry::{Geometry, GeometryError};
use serde::{Deserialize, Serialize};

/// Expected error of an actuator offset Δz, m (paper section 4.4).
pub const EXPECTED_DZ: f64 = 1e-4;
/// Expected error of a set-up length Δl, m.
pub const EXPECTED_DL: f64 = 1e-3;
/// Expected error of a PSD rotation Δφ, rad.
pub const EXPECTED_DPHI: f64 = 8.5e-3;
/// Expected error of a mounting rotation, rad.
pub const EXPECTED_MOUNT: f64 = 1e-3;

/// One identifiable parameter; arm indices are 0-based (arm `i + 1`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ErrorId {
    /// Offset of arm i's frame along its actuation direction z_i, m.
    Dz(usize),
    /// Error of the optical path length to PSD 1, m.
    Dl1,
    /// Error of the optical path length to PSD 2, m.
    Dl2,
    /// Error of PSD 1's rotation about the beam, rad.
    Dphiz1,
    /// Error of PSD 2's rotation about the beam, rad.
    Dphiz2,
    /// Rotation of arm i's actuator mounting about its local x, rad.
    MountRx(usize),
    /// Rotation of arm i's actuator mounting about its local y, rad.
    MountRy(usize),
}

/// Kinds of parameters sharing one column weight.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub enum ErrorKind {
    /// Actuator offsets (column weight fixed at 1).
    Dz,
    /// Set-up lengths.
    Length,
    /// PSD rotations.
    Angle,
    /// Mounting rotations.
    Mount,
}

impl ErrorId {
    /// The key as in ERRORS.toml, with the arm number (1-based) for arrays: `dz[2]`.
    pub fn name(&self) -> String {
        match self {
            ErrorId::Dz(i) => format!("dz[{}]", i + 1),
            ErrorId::Dl1 => "dl1".into(),
            ErrorId::Dl2 => "dl2".into(),
            ErrorId::Dphiz1 => "dphiz1".into(),
            ErrorId::Dphiz2 => "dphiz2".into(),
            ErrorId::MountRx(i) => format!("mount_rx[{}]", i + 1),
            ErrorId::MountRy(i) => format!("mount_ry[{}]", i + 1),
        }
    }

    /// Its key in ERRORS.toml (and `--params`): `dz`, `dl1`, …, `mount_ry`.
    pub fn key(&self) -> &'static str {
        match self {
            ErrorId::Dz(_) => "dz",
            ErrorId::Dl1 => "dl1",
            ErrorId::Dl2 => "dl2",
            ErrorId::Dphiz1 => "dphiz1",
            ErrorId::Dphiz2 => "dphiz2",
            ErrorId::MountRx(_) => "mount_rx",
            ErrorId::MountRy(_) => "mount_ry",
        }
    }

    /// The expected error (paper section 4.2/4.4), SI units.
    pub fn expected(&self) -> f64 {
        match self.kind() {
            ErrorKind::Dz => EXPECTED_DZ,
            ErrorKind::Length => EXPECTED_DL,
            ErrorKind::Angle => EXPECTED_DPHI,
            ErrorKind::Mount => EXPECTED_MOUNT,
        }
    }

    /// Which column weight it shares.
    pub fn kind(&self) -> ErrorKind {
        match self {
            ErrorId::Dz(_) => ErrorKind::Dz,
            ErrorId::Dl1 | ErrorId::Dl2 => ErrorKind::Length,
            ErrorId::Dphiz1 | ErrorId::Dphiz2 => ErrorKind::Angle,
            ErrorId::MountRx(_) | ErrorId::MountRy(_) => ErrorKind::Mount,
        }
    }

    /// Its value in `p`.
    pub fn get(&self, p: &GeometricErrors) -> f64 {
        match *self {
            ErrorId::Dz(i) => p.dz[i],
            ErrorId::Dl1 => p.dl1,
            ErrorId::Dl2 => p.dl2,
            ErrorId::Dphiz1 => p.dphiz1,
            ErrorId::Dphiz2 => p.dphiz2,
            ErrorId::MountRx(i) => p.mount_rx[i],
            ErrorId::MountRy(i) => p.mount_ry[i],
        }
    }

    /// A mutable reference to its value in `p`.
    pub fn get_mut<'a>(&self, p: &'a mut GeometricErrors) -> &'a mut f64 {
        match *self {
            ErrorId::Dz(i) => &mut p.dz[i],
            ErrorId::Dl1 => &mut p.dl1,
            ErrorId::Dl2 => &mut p.dl2,
            ErrorId::Dphiz1 => &mut p.dphiz1,
            ErrorId::Dphiz2 => &mut p.dphiz2,
            ErrorId::MountRx(i) => &mut p.mount_rx[i],
            ErrorId::MountRy(i) => &mut p.mount_ry[i],
        }
    }
}

/// The geometric errors, SI units, keys as in ERRORS.toml (all optional there).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GeometricErrors {
    /// Actuator frame offsets along z_i (third column of `base_frame`), m.
    pub dz: [f64; 6],
    /// Error of l1, m.
    pub dl1: f64,
    /// Error of l2, m.
    pub dl2: f64,
    /// Error of φz1, rad.
    pub dphiz1: f64,
    /// Error of φz2, rad.
    pub dphiz2: f64,
    /// Mounting rotations about each arm's local x, rad.
    pub mount_rx: [f64; 6],
    /// Mounting rotations about each arm's local y, rad.
    pub mount_ry: [f64; 6],
}

fn rx(t: f64) -> [[f64; 3]; 3] {
    let (s, c) = t.sin_cos();
    [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]
}

fn ry(t: f64) -> [[f64; 3]; 3] {
    let (s, c) = t.sin_cos();
    [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
}

impl GeometricErrors {
    /// `m` with the manipulator errors applied: b_i += Δz_i z_i (z_i the nominal third
    /// column of `base_frame`), then base_frame ← base_frame · Rx(rx_i) · Ry(ry_i).
    pub fn apply(&self, m: &Manipulator) -> Manipulator {
        let mut out = *m;
        for (i, arm) in out.arms.iter_mut().enumerate() {
            let z = arm.base_frame[2];
            for k in 0..3 {
                arm.base[k] += self.dz[i] * z[k];
            }
            if self.mount_rx[i] != 0.0 || self.mount_ry[i] != 0.0 {
                // Columns: B[:, j] → Σ_k B[:, k] M[k][j] with M = Rx · Ry (row-major).
                let (a, b) = (rx(self.mount_rx[i]), ry(self.mount_ry[i]));
                let mut mm = [[0.0; 3]; 3];
                for r in 0..3 {
                    for c in 0..3 {
                        mm[r][c] = (0..3).map(|k| a[r][k] * b[k][c]).sum();
                    }
                }
                let old = arm.base_frame;
                for j in 0..3 {
                    for row in 0..3 {
                        arm.base_frame[j][row] = (0..3).map(|k| old[k][row] * mm[k][j]).sum();
                    }
                }
            }
        }
        out
    }

    /// `geometry` with the arm errors (`dz`, `mount_rx`, `mount_ry`) added to its
    /// `[[arms]]` entries: the full flexure model of a manipulator with these errors.
    pub fn apply_to_geometry(&self, geometry: &Geometry) -> Result<Geometry, GeometryError> {
        let mut spec = geometry.spec().clone();
        for (i, arm) in spec.arms.iter_mut().enumerate().take(6) {
            arm.dz += self.dz[i];
            arm.mount_rx += self.mount_rx[i];
            arm.mount_ry += self.mount_ry[i];
        }
        Geometry::new(spec)
    }

    /// `setup` with the set-up errors applied.
    pub fn apply_setup(&self, setup: &Setup) -> Setup {
        setup.with_errors([self.dl1, self.dl2], [self.dphiz1, self.dphiz2])
    }
}

/// Which parameters are estimated, in column order of Φ.
#[derive(Debug, Clone, PartialEq)]
pub struct Selection(pub Vec<ErrorId>);

impl Selection {
    /// The paper's eight: Δz1 … Δz6, Δl1, Δφz2.
    pub fn paper() -> Selection {
        let mut v: Vec<ErrorId> = (0..6).map(ErrorId::Dz).collect();
        v.extend([ErrorId::Dl1, ErrorId::Dphiz2]);
        Selection(v)
    }

    /// From ERRORS.toml keys (`dz`, `dl1`, `dl2`, `dphiz1`, `dphiz2`, `mount_rx`,
    /// `mount_ry`; an array key selects all six arms).
    pub fn from_keys<S: AsRef<str>>(keys: &[S]) -> Result<Selection, CalibrationError> {
        let mut v = Vec::new();
        for k in keys {
            match k.as_ref().trim() {
                "dz" => v.extend((0..6).map(ErrorId::Dz)),
                "dl1" => v.push(ErrorId::Dl1),
                "dl2" => v.push(ErrorId::Dl2),
                "dphiz1" => v.push(ErrorId::Dphiz1),
                "dphiz2" => v.push(ErrorId::Dphiz2),
                "mount_rx" => v.extend((0..6).map(ErrorId::MountRx)),
                "mount_ry" => v.extend((0..6).map(ErrorId::MountRy)),
                other => {
                    return Err(CalibrationError::UnknownParameter(other.to_string()));
                }
            }
        }
        let mut seen = std::collections::HashSet::new();
        v.retain(|p| seen.insert(*p));
        if v.is_empty() {
            return Err(CalibrationError::EmptySelection);
        }
        Ok(Selection(v))
    }

    /// Number of parameters d.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Whether nothing is selected.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The selected values of `p`.
    pub fn values(&self, p: &GeometricErrors) -> Vec<f64> {
        self.0.iter().map(|id| id.get(p)).collect()
    }

    /// `p` with `delta` added to the selected parameters.
    pub fn add(&self, p: &GeometricErrors, delta: &[f64]) -> GeometricErrors {
        let mut out = *p;
        for (id, d) in self.0.iter().zip(delta) {
            *id.get_mut(&mut out) += d;
        }
        out
    }

    /// A [`GeometricErrors`] holding `values` for the selected parameters, zero elsewhere.
    pub fn to_parameters(&self, values: &[f64]) -> GeometricErrors {
        self.add(&GeometricErrors::default(), values)
    }
}
