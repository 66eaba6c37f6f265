//! The geometric errors a calibration estimates, and which of them it estimates.

use super::CalibrationError;
use super::setup::{Setup, SetupFrame};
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
/// Expected relative scale error of a PSD axis (dimensionless): 1 %, the size the
/// paper's separate experiment found.
pub const EXPECTED_SCALE: f64 = 1e-2;
/// Expected offset of the set-up frame along x or y, m.
pub const EXPECTED_SETUP_SHIFT: f64 = 5e-4;
/// Expected rotation of the set-up frame about x, y or z, rad.
pub const EXPECTED_SETUP_ROTATION: f64 = 5e-3;
/// Expected lost motion of an actuator, m (the paper's hysteresis was about 20 µm in
/// differences of readings).
pub const EXPECTED_BACKLASH: f64 = 1e-5;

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
    /// Relative scale error of PSD 1's axis k (0: x, 1: y), dimensionless.
    Psd1Scale(usize),
    /// Relative scale error of PSD 2's axis k (0: x, 1: y), dimensionless.
    Psd2Scale(usize),
    /// Offset of the set-up frame along the global x, m.
    SetupX,
    /// Offset of the set-up frame along the global y, m.
    SetupY,
    /// Rotation of the set-up frame about the global x (applied first), rad.
    SetupRx,
    /// Rotation of the set-up frame about the global y, rad.
    SetupRy,
    /// Rotation of the set-up frame about the global z (applied last), rad.
    SetupRz,
    /// Lost motion b_i of arm i's actuator along its axis, m.
    Backlash(usize),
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
    /// PSD scale errors.
    Scale,
    /// Offsets of the set-up frame.
    SetupShift,
    /// Rotations of the set-up frame.
    SetupRotation,
    /// Lost motion of the actuators.
    Backlash,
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
            ErrorId::Psd1Scale(k) => format!("psd1_scale[{}]", AXES[*k]),
            ErrorId::Psd2Scale(k) => format!("psd2_scale[{}]", AXES[*k]),
            ErrorId::Backlash(i) => format!("backlash[{}]", i + 1),
            other => other.key().into(),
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
            ErrorId::Psd1Scale(_) => "psd1_scale",
            ErrorId::Psd2Scale(_) => "psd2_scale",
            ErrorId::SetupX => "setup_x",
            ErrorId::SetupY => "setup_y",
            ErrorId::SetupRx => "setup_rx",
            ErrorId::SetupRy => "setup_ry",
            ErrorId::SetupRz => "setup_rz",
            ErrorId::Backlash(_) => "backlash",
        }
    }

    /// The expected error (paper section 4.2/4.4), SI units.
    pub fn expected(&self) -> f64 {
        match self.kind() {
            ErrorKind::Dz => EXPECTED_DZ,
            ErrorKind::Length => EXPECTED_DL,
            ErrorKind::Angle => EXPECTED_DPHI,
            ErrorKind::Mount => EXPECTED_MOUNT,
            ErrorKind::Scale => EXPECTED_SCALE,
            ErrorKind::SetupShift => EXPECTED_SETUP_SHIFT,
            ErrorKind::SetupRotation => EXPECTED_SETUP_ROTATION,
            ErrorKind::Backlash => EXPECTED_BACKLASH,
        }
    }

    /// Which column weight it shares.
    pub fn kind(&self) -> ErrorKind {
        match self {
            ErrorId::Dz(_) => ErrorKind::Dz,
            ErrorId::Dl1 | ErrorId::Dl2 => ErrorKind::Length,
            ErrorId::Dphiz1 | ErrorId::Dphiz2 => ErrorKind::Angle,
            ErrorId::MountRx(_) | ErrorId::MountRy(_) => ErrorKind::Mount,
            ErrorId::Psd1Scale(_) | ErrorId::Psd2Scale(_) => ErrorKind::Scale,
            ErrorId::SetupX | ErrorId::SetupY => ErrorKind::SetupShift,
            ErrorId::SetupRx | ErrorId::SetupRy | ErrorId::SetupRz => ErrorKind::SetupRotation,
            ErrorId::Backlash(_) => ErrorKind::Backlash,
        }
    }

    /// Its value in `p`.
    pub fn get(&self, p: &GeometricErrors) -> f64 {
        let mut copy = *p;
        *self.get_mut(&mut copy)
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
            ErrorId::Psd1Scale(k) => &mut p.psd1_scale[k],
            ErrorId::Psd2Scale(k) => &mut p.psd2_scale[k],
            ErrorId::SetupX => &mut p.setup_x,
            ErrorId::SetupY => &mut p.setup_y,
            ErrorId::SetupRx => &mut p.setup_rx,
            ErrorId::SetupRy => &mut p.setup_ry,
            ErrorId::SetupRz => &mut p.setup_rz,
            ErrorId::Backlash(i) => &mut p.backlash[i],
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
    /// Relative scale errors [sx, sy] of PSD 1's axes: reading = (1 + s) · true offset.
    pub psd1_scale: [f64; 2],
    /// Relative scale errors [sx, sy] of PSD 2's axes.
    pub psd2_scale: [f64; 2],
    /// Offset of the set-up frame (beam splitter and PSDs) along the global x, m.
    pub setup_x: f64,
    /// Offset of the set-up frame along the global y, m.
    pub setup_y: f64,
    /// Rotation of the set-up frame about the global x, rad (R = Rz · Ry · Rx about
    /// the global origin, then the offset).
    pub setup_rx: f64,
    /// Rotation of the set-up frame about the global y, rad.
    pub setup_ry: f64,
    /// Rotation of the set-up frame about the global z, rad.
    pub setup_rz: f64,
    /// Lost motion b_i of each actuator, m: the output is at r − b_i after the actuator
    /// last moved toward +r, at r + b_i after it last moved toward −r.
    pub backlash: [f64; 6],
}

/// Names of a PSD's two axes, for the parameter names.
const AXES: [&str; 2] = ["x", "y"];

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
    ///
    /// `chain_offsets[i]` (m, [`Nominal::chain_offsets`]) is how far along z_i arm i's
    /// chain starts beyond its base point (l0; 0 with the actuator first). The mount
    /// rotation turns the frame about the base point, as the geometry file's
    /// `mount_rx`/`mount_ry` do in the flexure model, so the chain's start turns with
    /// it: `base` += l0 (z_i′ − z_i).
    ///
    /// [`Nominal::chain_offsets`]: crate::nominal::Nominal::chain_offsets
    pub fn apply(&self, m: &Manipulator, chain_offsets: &[f64; 6]) -> Manipulator {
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
                let l0 = chain_offsets[i];
                if l0 != 0.0 {
                    for k in 0..3 {
                        arm.base[k] += l0 * (arm.base_frame[2][k] - z[k]);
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

    /// `setup` with the set-up errors applied: Δl, Δφz, the PSD scale errors and the
    /// set-up frame.
    pub fn apply_setup(&self, setup: &Setup) -> Setup {
        let mut s = setup.with_errors([self.dl1, self.dl2], [self.dphiz1, self.dphiz2]);
        for k in 0..2 {
            s.scale[0][k] += self.psd1_scale[k];
            s.scale[1][k] += self.psd2_scale[k];
        }
        s.frame = SetupFrame {
            x: s.frame.x + self.setup_x,
            y: s.frame.y + self.setup_y,
            rx: s.frame.rx + self.setup_rx,
            ry: s.frame.ry + self.setup_ry,
            rz: s.frame.rz + self.setup_rz,
        };
        s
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
    /// `mount_ry`, `psd1_scale`, `psd2_scale`, `setup_x`, `setup_y`, `setup_rx`,
    /// `setup_ry`, `setup_rz`, `backlash`; an array key selects all its entries: six
    /// arms, or a PSD's two axes).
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
                "psd1_scale" => v.extend((0..2).map(ErrorId::Psd1Scale)),
                "psd2_scale" => v.extend((0..2).map(ErrorId::Psd2Scale)),
                "setup_x" => v.push(ErrorId::SetupX),
                "setup_y" => v.push(ErrorId::SetupY),
                "setup_rx" => v.push(ErrorId::SetupRx),
                "setup_ry" => v.push(ErrorId::SetupRy),
                "setup_rz" => v.push(ErrorId::SetupRz),
                "backlash" => v.extend((0..6).map(ErrorId::Backlash)),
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
