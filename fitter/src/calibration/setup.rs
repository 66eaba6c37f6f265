//! The measurement set-up of the paper (section 3, figure 7): a laser on the mirror, a
//! beam splitter and two position-sensing detectors (PSDs), and the reconstruction of
//! the mirror's x, y, a, b from the four PSD readings (eq. 12).
//!
//! # Geometry
//! All in the global frame, SI units. The laser sits at `laser_offset` = p_L in the
//! mirror frame and emits along the mirror's +z. For a mirror pose (t, R) the beam
//! starts at s = t + R p_L with direction d = R e_z.
//!
//! The beam splitter is modelled by unfolding the optical path: PSD k (k = 1, 2) is the
//! plane z = p_L,z + l_k, normal to the nominal beam (+z), centred on the nominal beam
//! (x, y) = (p_L,x, p_L,y), at optical path length l_k from the laser in the neutral
//! pose. The spot is s + μ d with μ = (p_L,z + l_k − s_z) / d_z; its offset from the
//! centre is (ΔX_k, ΔY_k). PSD k is rotated by φz_k about the beam axis, so it reads
//! u_k = cos φ ΔX + sin φ ΔY, v_k = −sin φ ΔX + cos φ ΔY. PSD 1 sees the reflected
//! beam, so its x reading is mirrored: (x1, y1) = (−u_1, v_1); (x2, y2) = (u_2, v_2).
//! A spot with |u| or |v| beyond the half side of the active area is an error
//! ([`MeasureError::OffSensor`]), never a number.
//!
//! # Errors of a real set-up
//! A PSD axis may not read at its specified scale: it reads (1 + s) u, (1 + s) v
//! ([`Setup::scale`]; a scaled reading beyond the active area is
//! [`MeasureError::ScaledOffSensor`]). The set-up as a whole (beam splitter and the
//! PSDs) may sit off the manipulator's frame ([`Setup::frame`], [`SetupFrame`]): its
//! points are at R p + o with R = Rz · Ry · Rx about the global origin and o = (x, y, 0).
//! The beam is then expressed in set-up coordinates, (Rᵀ (s − o), Rᵀ d), before the
//! spots are found; the unfolding of the beam splitter is unchanged, since a splitter
//! moving rigidly with the PSDs moves PSD 1's mirror image rigidly with them. To first
//! order x, y, rx, ry shift the measured pose by a constant, rz adds to φz1 and φz2
//! alike (and shifts both PSDs' centres by rz × p_L), and a z offset would equal
//! Δl1 = Δl2 exactly.
//!
//! # Reconstruction (eq. 12)
//! With the *nominal* set-up (l1, l2, φz1, φz2) the readings are turned back into
//! offsets (ΔX_k, ΔY_k) (undo the mirror and the rotation; with φ = 0 this is
//! ΔX1 = −x1, ΔY1 = y1, ΔX2 = x2, ΔY2 = y2). The beam's slopes are
//! m_x = (ΔX2 − ΔX1)/(l2 − l1), m_y = (ΔY2 − ΔY1)/(l2 − l1). A rotation b about y
//! tilts the beam to d = (sin b, 0, cos b), so m_x = tan b; a rotation a about x tilts
//! it to d = (0, −sin a, cos a), so m_y = −tan a. Hence
//!
//! a = atan((y1 − y2)/(l2 − l1)),  b = atan((x2 + x1)/(l2 − l1)),
//!
//! the paper's eq. 12 with its signs (exact for a rotation about one axis; with both,
//! d = (2λ0λ2, −2λ0λ1, 1 − 2λ1² − 2λ2²) in the pose's Euler parameters λ1 = sin(a/2),
//! λ2 = sin(b/2), so the error is of third order in the angles).
//!
//! x, y: the beam extrapolated back to the laser's nominal plane z = p_L,z crosses it
//! at X0 = ΔX1 − l1 m_x (and Y0 likewise), relative to the nominal laser point. For a
//! pure translation (any z) this is exactly (t_x, t_y). A rotation also moves the laser
//! point itself (by R p_L − p_L) and the beam travels from there to the plane; with the
//! measured a, b (c = 0) and assuming t_z = 0 the crossing point of a mirror at
//! t_x = t_y = 0 is o = (R̂ p_L − p_L)_xy + m (p_L,z − (R̂ p_L)_z), which is subtracted:
//! x = X0 − o_x, y = Y0 − o_y. This is exact for pure translations and for rotations
//! about x or y alone at z = 0; in general it equals the pose's x, y to second order
//! (the unmeasured z and c enter as −t_z m and as the laser point's motion c × p_L).
//!
//! # The six-DOF option: a second laser onto PSD 3 ([`ThirdSensor`])
//! The two PSDs cannot see z and c (a translation along the beam and a rotation about
//! it), so the z lift of the vertical arms is unobservable (paper section 6: "for an
//! overall calibration a six DOF measurement should be performed"). The six-DOF set-up
//! adds a second laser diode on the mirror carrier, at p_3 (default the same point as
//! the first, (10 mm, 0, 0) in the mirror frame), emitting along the mirror's +x, straight
//! (no beam splitter) onto PSD 3: a plane normal to the nominal beam (+x) at optical path
//! length l_3 (default 25 mm), centred on the nominal beam (y, z) = (p_3,y, p_3,z),
//! rotated by φx_3 about the beam, of the same type as PSD 2 (10 × 10 mm, 1.11 µm per
//! axis). With s = t + R p_3 and d = R e_x the spot is s + μ d, μ = (p_3,x + l_3 − s_x)
//! / d_x; its offsets (ΔY_3, ΔZ_3) are read as y3 = cos φ ΔY + sin φ ΔZ,
//! z3 = −sin φ ΔY + cos φ ΔZ. To first order ΔY_3 = t_y + c (p_3,x + l_3) − a p_3,z and
//! ΔZ_3 = t_z − b (p_3,x + l_3) + a p_3,y. PSDs 1 and 2 see w = t_y + c p_L,x (not t_y
//! and c apart), a and b; so c = (ΔY_3 − w) / (p_3,x + l_3 − p_L,x), a lever of l_3 =
//! 25 mm with the default p_3 = p_L, then t_y = w − c p_L,x, and z = ΔZ_3 + b · 35 mm.
//! Noise (default set-up, 1 σ, first order at the neutral pose, PSD 1 0.83 µm, PSDs 2
//! and 3 1.11 µm): a, b 34.7 µrad and x, w 1.22 µm as with two PSDs;
//! c √(1.11² + 1.22²) µm / 25 mm ≈ 66 µrad; z √(1.11² + (35 mm · 34.7 µrad)²) ≈ 1.64 µm;
//! and y, now separated from c p_L,x, √((1.4 · 1.22)² + (0.4 · 1.11)²) ≈ 1.76 µm (the
//! two-PSD y is w, 1.22 µm, which takes c = 0).
//!
//! Reconstruction ([`Setup::reconstruct_pose`]): the six readings x1, y1, x2, y2, y3, z3
//! are inverted exactly through the nominal set-up's model (Newton's method on the six
//! equations, started from eq. 12 with z = c = 0), giving all six pose coordinates; for
//! noise-free readings of the nominal set-up this is the pose itself.

// Index loops over small fixed-size arrays (3-vectors, matrix rows, the two PSDs)
// read more plainly than zipped iterators.
#![allow(clippy::needless_range_loop)]
// `!(x > limit)` is deliberate: it is also true for NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
use flexfit_kinematics::Pose;
use flexfit_reference::geometry::MeasurementSpec;

/// Why a reading cannot be produced or interpreted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeasureError {
    /// The laser spot misses a PSD's active area.
    #[error(
        "the laser spot misses PSD {psd} at pose x = {:.6e} m, y = {:.6e} m, z = {:.6e} m, a = {:.6e} rad, b = {:.6e} rad, c = {:.6e} rad: it is at ({:.6e}, {:.6e}) m on the sensor, whose active area is ±{half_size:.3e} m",
        pose[0], pose[1], pose[2], pose[3], pose[4], pose[5], spot[0], spot[1]
    )]
    OffSensor {
        /// 1, 2 or 3.
        psd: u8,
        /// The mirror pose \[x, y, z, a, b, c\] (m, rad).
        pose: [f64; 6],
        /// The spot in the PSD's reading axes (before PSD 1's mirroring), m.
        spot: [f64; 2],
        /// Half side of the active area, m.
        half_size: f64,
    },
    /// A simulated reading with its noise lies beyond the PSD's active area (the
    /// noise-free spot was on it).
    #[error(
        "with its noise the reading of PSD {psd}, ({:.6e}, {:.6e}) m, lies beyond its active area ±{half_size:.3e} m: a real sensor reports no such reading; lower --noise-scale",
        reading[0], reading[1]
    )]
    NoisyOffSensor {
        /// 1, 2 or 3.
        psd: u8,
        /// The noisy reading, m.
        reading: [f64; 2],
        /// Half side of the active area, m.
        half_size: f64,
    },
    /// A PSD's scale error takes its reading beyond its active area (the spot itself
    /// is on it).
    #[error(
        "the scale error (1 + {:.4e}, 1 + {:.4e}) of PSD {psd} puts its reading ({:.6e}, {:.6e}) m beyond its active area ±{half_size:.3e} m: a real sensor reports no such reading; keep the poses further inside (plan-poses --margin) or check psd{psd}_scale",
        scale[0], scale[1], reading[0], reading[1]
    )]
    ScaledOffSensor {
        /// 1 or 2.
        psd: u8,
        /// The scaled reading along the PSD's axes (before PSD 1's mirroring), m.
        reading: [f64; 2],
        /// The relative scale errors [sx, sy].
        scale: [f64; 2],
        /// Half side of the active area, m.
        half_size: f64,
    },
    /// The beam does not travel toward the PSDs (its z component, or for PSD 3 the
    /// second beam's x component, is not positive).
    #[error("the beam does not reach the PSDs at pose {pose:?} (beam direction z = {dz:.3e})")]
    BeamAway {
        /// The mirror pose.
        pose: [f64; 6],
        /// z component of the beam direction.
        dz: f64,
    },
    /// A pose or reading is NaN or ±∞, or a rotation is not representable.
    #[error("{0}")]
    Invalid(String),
}

/// Which sensors a set-up has, and so which pose coordinates it measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SetupKind {
    /// The paper's PSDs 1 and 2: x, y, a, b.
    TwoPsd,
    /// PSDs 1 and 2 plus the [`ThirdSensor`]: all six, x, y, z, a, b, c.
    SixDof,
}

impl SetupKind {
    /// Equations per pose: 4 or 6.
    pub fn rows(self) -> usize {
        match self {
            SetupKind::TwoPsd => 4,
            SetupKind::SixDof => 6,
        }
    }

    /// The measured coordinates in equation order: x, y, a, b (eq. 12), then z, c for
    /// the six-DOF set-up.
    pub fn coordinates(self) -> &'static [&'static str] {
        match self {
            SetupKind::TwoPsd => &["x", "y", "a", "b"],
            SetupKind::SixDof => &["x", "y", "a", "b", "z", "c"],
        }
    }

    /// Whether equation `k` (0-based within a pose) is a translation (m) rather than a
    /// rotation (rad): x, y and z.
    pub fn is_translation(self, k: usize) -> bool {
        k < 2 || k == 4
    }

    /// The name on the command line: `two-psd` or `six-dof`.
    pub fn name(self) -> &'static str {
        match self {
            SetupKind::TwoPsd => "two-psd",
            SetupKind::SixDof => "six-dof",
        }
    }
}

/// The third sensor of the six-DOF set-up (see the module docs): a second laser on the
/// mirror emitting along the mirror's +x straight onto PSD 3. Not in the geometry's
/// `[measurement]` table (whose keys are fixed); [`ThirdSensor::default_for`] gives the
/// documented values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThirdSensor {
    /// Position of the second laser in the mirror frame, m (beam along mirror +x).
    pub laser_offset: [f64; 3],
    /// Optical path length l3 from the second laser to PSD 3, m.
    pub l: f64,
    /// Rotation φx3 of PSD 3 about its beam axis, rad.
    pub phi: f64,
    /// Half side of PSD 3's square active area, m.
    pub half_size: f64,
    /// PSD 3's reading noise per axis (1 σ), m.
    pub noise: f64,
}

/// Default path length l3 from the second laser to PSD 3, m.
pub const PSD3_L: f64 = 25e-3;
/// Default reading noise of PSD 3 per axis (1 σ), m: PSD 2's 1.11 µm (the poorer of the
/// paper's two; PSD 3 gets the whole, unsplit beam, so this is conservative).
pub const PSD3_NOISE: f64 = 1.11e-6;

impl ThirdSensor {
    /// The default third sensor for a two-PSD set-up: the second laser on the first's
    /// carrier (same point), l3 = [`PSD3_L`], φx3 = 0, PSD 3 of the size of PSDs 1 and 2
    /// with noise [`PSD3_NOISE`].
    pub fn default_for(two: &Setup) -> ThirdSensor {
        ThirdSensor {
            laser_offset: two.laser_offset,
            l: PSD3_L,
            phi: 0.0,
            half_size: two.half_size,
            noise: PSD3_NOISE,
        }
    }
}

/// The measurement set-up: where the laser and the two PSDs are.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setup {
    /// Laser position in the mirror frame, m.
    pub laser_offset: [f64; 3],
    /// Optical path lengths [l1, l2] from the laser to PSD 1 and 2, m.
    pub l: [f64; 2],
    /// Rotations [φz1, φz2] of PSD 1 and 2 about the beam axis, rad.
    pub phi_z: [f64; 2],
    /// Half side of each PSD's square active area, m.
    pub half_size: f64,
    /// Reading noise per axis (1 σ) of PSD 1 and 2, m.
    pub noise: [f64; 2],
    /// Encoder quantisation step, m (0 = none).
    pub encoder_resolution: f64,
    /// The third sensor of the six-DOF set-up; `None`: the paper's two PSDs.
    pub third: Option<ThirdSensor>,
    /// Relative scale errors [[sx, sy] of PSD 1, [sx, sy] of PSD 2]: each reads
    /// (1 + s) × the spot's true offset along its axis (zero nominally).
    pub scale: [[f64; 2]; 2],
    /// Where the set-up frame (beam splitter and all PSDs) is relative to the
    /// manipulator's; the lasers stay on the mirror (zero nominally).
    pub frame: SetupFrame,
}

/// The set-up frame relative to the manipulator's: rotated about the global origin by
/// R = Rz(rz) · Ry(ry) · Rx(rx), then offset by (x, y, 0); a point p of the set-up is at
/// R p + (x, y, 0). A z offset is not a parameter: it equals Δl1 = Δl2 exactly.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SetupFrame {
    /// Offset along the global x, m.
    pub x: f64,
    /// Offset along the global y, m.
    pub y: f64,
    /// Rotation about the global x (applied first), rad.
    pub rx: f64,
    /// Rotation about the global y, rad.
    pub ry: f64,
    /// Rotation about the global z (applied last), rad.
    pub rz: f64,
}

impl SetupFrame {
    /// Whether this is the manipulator's frame itself.
    pub fn is_identity(&self) -> bool {
        *self == SetupFrame::default()
    }

    /// R = Rz · Ry · Rx, row-major.
    pub fn rotation(&self) -> [[f64; 3]; 3] {
        let (sx, cx) = self.rx.sin_cos();
        let (sy, cy) = self.ry.sin_cos();
        let (sz, cz) = self.rz.sin_cos();
        [
            [cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx],
            [sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx],
            [-sy, cy * sx, cy * cx],
        ]
    }

    /// A beam (start `s`, direction `d`, global frame) in set-up coordinates:
    /// (Rᵀ (s − o), Rᵀ d) with o = (x, y, 0).
    pub fn to_local(&self, s: [f64; 3], d: [f64; 3]) -> ([f64; 3], [f64; 3]) {
        if self.is_identity() {
            return (s, d);
        }
        let r = self.rotation();
        let rel = [s[0] - self.x, s[1] - self.y, s[2]];
        let t = |v: [f64; 3]| -> [f64; 3] {
            std::array::from_fn(|j| r[0][j] * v[0] + r[1][j] * v[1] + r[2][j] * v[2])
        };
        (t(rel), t(d))
    }
}

impl Setup {
    /// The set-up of a geometry's `[measurement]` table.
    pub fn from_spec(spec: &MeasurementSpec) -> Setup {
        Setup {
            laser_offset: spec.laser_offset,
            l: [spec.l1, spec.l2],
            phi_z: [spec.phi_z1, spec.phi_z2],
            half_size: spec.psd_half_size,
            noise: [spec.noise_psd1, spec.noise_psd2],
            encoder_resolution: spec.encoder_resolution,
            third: None,
            scale: [[0.0; 2]; 2],
            frame: SetupFrame::default(),
        }
    }

    /// This set-up with the default [`ThirdSensor`] added (the six-DOF set-up).
    pub fn six_dof(&self) -> Setup {
        Setup {
            third: Some(ThirdSensor::default_for(self)),
            ..*self
        }
    }

    /// This set-up as `kind`: with the default third sensor for
    /// [`SetupKind::SixDof`] (keeping one already there), without one for
    /// [`SetupKind::TwoPsd`].
    pub fn with_kind(&self, kind: SetupKind) -> Setup {
        match (kind, self.third) {
            (SetupKind::TwoPsd, _) => Setup {
                third: None,
                ..*self
            },
            (SetupKind::SixDof, Some(_)) => *self,
            (SetupKind::SixDof, None) => self.six_dof(),
        }
    }

    /// Which sensors it has.
    pub fn kind(&self) -> SetupKind {
        if self.third.is_some() {
            SetupKind::SixDof
        } else {
            SetupKind::TwoPsd
        }
    }

    /// This set-up with the errors Δl1, Δl2 (m) and Δφz1, Δφz2 (rad) added.
    pub fn with_errors(&self, dl: [f64; 2], dphi: [f64; 2]) -> Setup {
        let mut s = *self;
        for k in 0..2 {
            s.l[k] += dl[k];
            s.phi_z[k] += dphi[k];
        }
        s
    }

    /// The PSD readings [x1, y1, x2, y2] (m) of the mirror at `pose`, noise-free.
    pub fn readings(&self, pose: &Pose) -> Result<[f64; 4], MeasureError> {
        let p = pose.to_array();
        let r = pose
            .rotation()
            .map_err(|e| MeasureError::Invalid(format!("pose {p:?}: {e}")))?;
        let pl = self.laser_offset;
        let mut s = [0.0; 3];
        let mut d = [0.0; 3];
        for i in 0..3 {
            s[i] = p[i] + r[i][0] * pl[0] + r[i][1] * pl[1] + r[i][2] * pl[2];
            d[i] = r[i][2];
        }
        let (s, d) = self.frame.to_local(s, d);
        if !(d[2] > 1e-6) {
            return Err(MeasureError::BeamAway { pose: p, dz: d[2] });
        }
        let mut out = [0.0; 4];
        for k in 0..2 {
            let mu = (pl[2] + self.l[k] - s[2]) / d[2];
            let dx = s[0] + mu * d[0] - pl[0];
            let dy = s[1] + mu * d[1] - pl[1];
            let (sn, cs) = self.phi_z[k].sin_cos();
            let u = cs * dx + sn * dy;
            let v = -sn * dx + cs * dy;
            if !(u.abs() <= self.half_size && v.abs() <= self.half_size) {
                return Err(MeasureError::OffSensor {
                    psd: k as u8 + 1,
                    pose: p,
                    spot: [u, v],
                    half_size: self.half_size,
                });
            }
            let read = [(1.0 + self.scale[k][0]) * u, (1.0 + self.scale[k][1]) * v];
            if !(read[0].abs() <= self.half_size && read[1].abs() <= self.half_size) {
                return Err(MeasureError::ScaledOffSensor {
                    psd: k as u8 + 1,
                    reading: read,
                    scale: self.scale[k],
                    half_size: self.half_size,
                });
            }
            out[2 * k] = if k == 0 { -read[0] } else { read[0] };
            out[2 * k + 1] = read[1];
        }
        Ok(out)
    }

    /// PSD 3's readings [y3, z3] (m) of the mirror at `pose`, noise-free (module docs);
    /// an error if the set-up has no third sensor.
    pub fn readings3(&self, pose: &Pose) -> Result<[f64; 2], MeasureError> {
        let t = self.third.ok_or_else(|| {
            MeasureError::Invalid("the set-up has no third sensor (PSD 3)".into())
        })?;
        let p = pose.to_array();
        let r = pose
            .rotation()
            .map_err(|e| MeasureError::Invalid(format!("pose {p:?}: {e}")))?;
        let pl = t.laser_offset;
        let mut s = [0.0; 3];
        let mut d = [0.0; 3];
        for i in 0..3 {
            s[i] = p[i] + r[i][0] * pl[0] + r[i][1] * pl[1] + r[i][2] * pl[2];
            d[i] = r[i][0];
        }
        let (s, d) = self.frame.to_local(s, d);
        if !(d[0] > 1e-6) {
            return Err(MeasureError::BeamAway { pose: p, dz: d[0] });
        }
        let mu = (pl[0] + t.l - s[0]) / d[0];
        let dy = s[1] + mu * d[1] - pl[1];
        let dz = s[2] + mu * d[2] - pl[2];
        let (sn, cs) = t.phi.sin_cos();
        let u = cs * dy + sn * dz;
        let v = -sn * dy + cs * dz;
        if !(u.abs() <= t.half_size && v.abs() <= t.half_size) {
            return Err(MeasureError::OffSensor {
                psd: 3,
                pose: p,
                spot: [u, v],
                half_size: t.half_size,
            });
        }
        Ok([u, v])
    }

    /// All readings of this set-up at `pose`: x1, y1, x2, y2 and, for the six-DOF
    /// set-up, y3, z3 (zero otherwise).
    pub fn all_readings(&self, pose: &Pose) -> Result<[f64; 6], MeasureError> {
        let r = self.readings(pose)?;
        let r3 = match self.third {
            Some(_) => self.readings3(pose)?,
            None => [0.0; 2],
        };
        Ok([r[0], r[1], r[2], r[3], r3[0], r3[1]])
    }

    /// The measured coordinates in [`SetupKind::coordinates`] order, x, y, a, b (z, c):
    /// eq. 12 ([`Setup::reconstruct`]) for two PSDs; for the six-DOF set-up the full pose
    /// of [`Setup::reconstruct_pose`] rearranged. `readings` as [`Setup::all_readings`].
    pub fn measure(&self, readings: &[f64; 6]) -> Result<[f64; 6], MeasureError> {
        match self.third {
            None => {
                let m = self.reconstruct(&[readings[0], readings[1], readings[2], readings[3]])?;
                Ok([m[0], m[1], m[2], m[3], 0.0, 0.0])
            }
            Some(_) => {
                let p = self.reconstruct_pose(readings)?;
                Ok([p[0], p[1], p[3], p[4], p[2], p[5]])
            }
        }
    }

    /// The mirror pose [x, y, z, a, b, c] (m, rad) whose readings with this set-up
    /// taken as nominal are `readings` = [x1, y1, x2, y2, y3, z3]: Newton's method on
    /// the six equations (central-difference Jacobian, step 1e-7), started from eq. 12
    /// with z = c = 0, iterated until the step is below 1e-15 (the PSDs taken as
    /// unbounded). Needs the third sensor.
    pub fn reconstruct_pose(&self, readings: &[f64; 6]) -> Result<[f64; 6], MeasureError> {
        if self.third.is_none() {
            return Err(MeasureError::Invalid(
                "the six-DOF reconstruction needs the third sensor (PSD 3)".into(),
            ));
        }
        if !readings.iter().all(|v| v.is_finite()) {
            return Err(MeasureError::Invalid(format!(
                "PSD readings {readings:?} are not finite"
            )));
        }
        let mut model = *self;
        model.half_size = f64::INFINITY;
        if let Some(t) = model.third.as_mut() {
            t.half_size = f64::INFINITY;
        }
        let f = |p: &[f64; 6]| -> Result<[f64; 6], MeasureError> {
            let r = model.all_readings(&Pose::from_array(*p))?;
            Ok(std::array::from_fn(|k| r[k] - readings[k]))
        };
        let m = self.reconstruct(&[readings[0], readings[1], readings[2], readings[3]])?;
        let mut p = [m[0], m[1], 0.0, m[2], m[3], 0.0];
        const H: f64 = 1e-7;
        for _ in 0..50 {
            let r0 = f(&p)?;
            let mut jac = nalgebra::SMatrix::<f64, 6, 6>::zeros();
            for j in 0..6 {
                let (mut a, mut b) = (p, p);
                a[j] += H;
                b[j] -= H;
                let (fa, fb) = (f(&a)?, f(&b)?);
                for i in 0..6 {
                    jac[(i, j)] = (fa[i] - fb[i]) / (2.0 * H);
                }
            }
            let rhs = nalgebra::SVector::<f64, 6>::from_fn(|i, _| -r0[i]);
            let step = jac.lu().solve(&rhs).ok_or_else(|| {
                MeasureError::Invalid(format!(
                    "readings {readings:?}: the six-DOF set-up's equations are singular at pose {p:?}"
                ))
            })?;
            for k in 0..6 {
                p[k] += step[k];
            }
            let size = step.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if !size.is_finite() {
                break;
            }
            if size < 1e-15 {
                return Ok(p);
            }
        }
        // Rounding may keep the last step just above 1e-15; accept a residual at the
        // readings' precision.
        let r = f(&p)?;
        if p.iter().all(|v| v.is_finite()) && r.iter().all(|v| v.abs() < 1e-14) {
            return Ok(p);
        }
        Err(MeasureError::Invalid(format!(
            "readings {readings:?}: no pose reproduces them (Newton's method did not converge)"
        )))
    }

    /// The measured [x, y, a, b] (m, rad) from PSD readings [x1, y1, x2, y2], with this
    /// set-up taken as nominal (eq. 12 and the back-extrapolation of the module docs).
    pub fn reconstruct(&self, readings: &[f64; 4]) -> Result<[f64; 4], MeasureError> {
        if !readings.iter().all(|v| v.is_finite()) {
            return Err(MeasureError::Invalid(format!(
                "PSD readings {readings:?} are not finite"
            )));
        }
        let mut dx = [0.0; 2];
        let mut dy = [0.0; 2];
        for k in 0..2 {
            let u = if k == 0 { -readings[0] } else { readings[2] };
            let v = readings[2 * k + 1];
            let (sn, cs) = self.phi_z[k].sin_cos();
            dx[k] = cs * u - sn * v;
            dy[k] = sn * u + cs * v;
        }
        let span = self.l[1] - self.l[0];
        let mx = (dx[1] - dx[0]) / span;
        let my = (dy[1] - dy[0]) / span;
        let a = (-my).atan();
        let b = mx.atan();
        let x0 = dx[0] - self.l[0] * mx;
        let y0 = dy[0] - self.l[0] * my;
        // Laser point of a mirror rotated by (a, b, 0) at t = 0, and where its beam
        // (slopes as measured) crosses the laser's nominal plane.
        let rot = Pose::new(0.0, 0.0, 0.0, a, b, 0.0)
            .rotation()
            .map_err(|e| MeasureError::Invalid(format!("angles a = {a}, b = {b}: {e}")))?;
        let pl = self.laser_offset;
        let rp = |i: usize| rot[i][0] * pl[0] + rot[i][1] * pl[1] + rot[i][2] * pl[2];
        let back = pl[2] - rp(2);
        let ox = rp(0) - pl[0] + mx * back;
        let oy = rp(1) - pl[1] + my * back;
        Ok([x0 - ox, y0 - oy, a, b])
    }
}
