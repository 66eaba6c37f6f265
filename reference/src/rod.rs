//! The exact shooting map of one straight member: the extensible Kirchhoff rod.
//!
//! With no distributed loads the internal force n is constant along the rod and the
//! internal moment is affine in the position, m(s) = m₀ − r(s) × n, so the shape only
//! needs the kinematic state (r, q) to be integrated:
//! r' = (1 + N/EA) R e₁,  q' = ½ q ⊗ (0, κ),  κ = C⁻¹ Rᵀ m,  C = diag(GJ, EIy, EIz).
//! Everything is expressed in the member's start frame (r(0) = 0, R(0) = I), so the map
//! depends on the six start-end unknowns (n, m₀) only and is independent of rigid motion.
//!
//! The integrator is Gragg–Bulirsch–Stoer with a fixed step sequence (2, 4, …, 12) and
//! fixed segment count: an explicit order-12 scheme whose result is a smooth function of
//! (n, m₀), which Newton needs, and whose last two extrapolation columns give an error
//! estimate for free, which the automatic discretisation uses.

use crate::section::Stiffness;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// The step sequence of the extrapolation: order 2·len = 12.
const SEQUENCE: [usize; 6] = [2, 4, 6, 8, 10, 12];

/// What the rod equations need of one member.
#[derive(Debug, Clone, Copy)]
pub struct Rod {
    /// Length of the undeformed member, m.
    pub length: f64,
    inv_ea: f64,
    inv_gj: f64,
    inv_eiy: f64,
    inv_eiz: f64,
}

/// The end state of a rod shot from its start frame.
#[derive(Debug, Clone, Copy)]
pub struct Shot {
    /// Position of the end in the start frame, m.
    pub position: Vector3<f64>,
    /// Rotation of the end frame relative to the start frame.
    pub rotation: UnitQuaternion<f64>,
    /// Internal moment at the end, in the start frame, N m.
    pub moment_end: Vector3<f64>,
    /// Estimated discretisation error: position error / length + rotation error (rad).
    pub error: f64,
}

/// One point along a deformed rod (for stresses and plots).
#[derive(Debug, Clone, Copy)]
pub struct Station {
    /// Arc length from the start, m.
    pub s: f64,
    /// Position in the start frame, m.
    pub position: Vector3<f64>,
    /// Internal force in the local (material) frame at s, N.
    pub force_local: Vector3<f64>,
    /// Internal moment in the local (material) frame at s, N m.
    pub moment_local: Vector3<f64>,
}

/// The states of `L` independent rods integrated side by side (component-major).
type Lanes<const L: usize> = [[f64; L]; 7];

/// Shoots `L` rods at once over `segments` GBS macro steps each, for the start force n (N)
/// and start moment m₀ (N m) of `w[l]` = (n, m₀), both in the start frame. The
/// integrations are independent chains of dependent operations, so running them side by
/// side fills the pipeline (and the vector units); no lane reads another's numbers, so
/// lane `l`'s result does not depend on what the other lanes hold.
pub fn shoot_lanes<const L: usize>(
    rods: [&Rod; L],
    segments: usize,
    w: &[[f64; 6]; L],
) -> [Shot; L] {
    let segments = segments.max(1);
    let p = LaneParams::new(rods, segments, w);
    let mut y: Lanes<L> = [[0.0; L]; 7];
    y[3] = [1.0; L];
    let mut error = [0.0f64; L];
    for _ in 0..segments {
        let err = p.gbs_step(&mut y);
        for l in 0..L {
            error[l] = error[l].max(err[l]);
        }
    }
    std::array::from_fn(|l| {
        let position = Vector3::new(y[0][l], y[1][l], y[2][l]);
        let rotation =
            UnitQuaternion::new_normalize(Quaternion::new(y[3][l], y[4][l], y[5][l], y[6][l]));
        let n = Vector3::new(w[l][0], w[l][1], w[l][2]);
        let m0 = Vector3::new(w[l][3], w[l][4], w[l][5]);
        Shot {
            position,
            rotation,
            moment_end: m0 - position.cross(&n),
            error: error[l],
        }
    })
}

/// The deformed shapes of `L` rods at `segments + 1` equally spaced stations each, lane
/// by lane with exactly the arithmetic of [`shoot_lanes`] (the last station is its shot).
pub fn stations_lanes<const L: usize>(
    rods: [&Rod; L],
    segments: usize,
    w: &[[f64; 6]; L],
) -> [Vec<Station>; L] {
    let segments = segments.max(1);
    let p = LaneParams::new(rods, segments, w);
    let mut y: Lanes<L> = [[0.0; L]; 7];
    y[3] = [1.0; L];
    let mut out: [Vec<Station>; L] = std::array::from_fn(|_| Vec::with_capacity(segments + 1));
    for i in 0..=segments {
        for l in 0..L {
            let h = rods[l].length / segments as f64;
            let n = Vector3::new(w[l][0], w[l][1], w[l][2]);
            let m0 = Vector3::new(w[l][3], w[l][4], w[l][5]);
            let position = Vector3::new(y[0][l], y[1][l], y[2][l]);
            let q =
                UnitQuaternion::new_normalize(Quaternion::new(y[3][l], y[4][l], y[5][l], y[6][l]));
            let m = m0 - position.cross(&n);
            out[l].push(Station {
                s: i as f64 * h,
                position,
                force_local: q.inverse_transform_vector(&n),
                moment_local: q.inverse_transform_vector(&m),
            });
        }
        if i < segments {
            p.gbs_step(&mut y);
        }
    }
    out
}

/// Per-lane constants of [`shoot_lanes`].
struct LaneParams<const L: usize> {
    n: [[f64; L]; 3],
    m0: [[f64; L]; 3],
    inv_ea: [f64; L],
    inv_gj: [f64; L],
    inv_eiy: [f64; L],
    inv_eiz: [f64; L],
    big_h: [f64; L],
    length: [f64; L],
}

impl<const L: usize> LaneParams<L> {
    fn new(rods: [&Rod; L], segments: usize, w: &[[f64; 6]; L]) -> Self {
        LaneParams {
            n: std::array::from_fn(|k| std::array::from_fn(|l| w[l][k])),
            m0: std::array::from_fn(|k| std::array::from_fn(|l| w[l][3 + k])),
            inv_ea: std::array::from_fn(|l| rods[l].inv_ea),
            inv_gj: std::array::from_fn(|l| rods[l].inv_gj),
            inv_eiy: std::array::from_fn(|l| rods[l].inv_eiy),
            inv_eiz: std::array::from_fn(|l| rods[l].inv_eiz),
            big_h: std::array::from_fn(|l| rods[l].length / segments as f64),
            length: std::array::from_fn(|l| rods[l].length),
        }
    }

    /// The rod equations r' = (1 + N/EA) R e₁, q' = ½ q ⊗ (0, κ) per lane.
    #[inline(always)]
    fn rhs(&self, y: &Lanes<L>) -> Lanes<L> {
        let mut out = [[0.0; L]; 7];
        for l in 0..L {
            let (qw, qx, qy, qz) = (y[3][l], y[4][l], y[5][l], y[6][l]);
            // normalising here keeps R orthogonal whatever the drift of |q|
            let inv = 1.0 / (qw * qw + qx * qx + qy * qy + qz * qz);
            let (w, x, yy, z) = (qw, qx, qy, qz);
            let r00 = 1.0 - 2.0 * (yy * yy + z * z) * inv;
            let r01 = 2.0 * (x * yy - w * z) * inv;
            let r02 = 2.0 * (x * z + w * yy) * inv;
            let r10 = 2.0 * (x * yy + w * z) * inv;
            let r11 = 1.0 - 2.0 * (x * x + z * z) * inv;
            let r12 = 2.0 * (yy * z - w * x) * inv;
            let r20 = 2.0 * (x * z - w * yy) * inv;
            let r21 = 2.0 * (yy * z + w * x) * inv;
            let r22 = 1.0 - 2.0 * (x * x + yy * yy) * inv;
            let (nx, ny, nz) = (self.n[0][l], self.n[1][l], self.n[2][l]);
            let (px, py, pz) = (y[0][l], y[1][l], y[2][l]);
            let mx = self.m0[0][l] - (py * nz - pz * ny);
            let my = self.m0[1][l] - (pz * nx - px * nz);
            let mz = self.m0[2][l] - (px * ny - py * nx);
            let kx = (r00 * mx + r10 * my + r20 * mz) * self.inv_gj[l];
            let ky = (r01 * mx + r11 * my + r21 * mz) * self.inv_eiy[l];
            let kz = (r02 * mx + r12 * my + r22 * mz) * self.inv_eiz[l];
            let axial = r00 * nx + r10 * ny + r20 * nz;
            let stretch = 1.0 + axial * self.inv_ea[l];
            out[0][l] = r00 * stretch;
            out[1][l] = r10 * stretch;
            out[2][l] = r20 * stretch;
            out[3][l] = 0.5 * (-qx * kx - qy * ky - qz * kz);
            out[4][l] = 0.5 * (qw * kx + qy * kz - qz * ky);
            out[5][l] = 0.5 * (qw * ky + qz * kx - qx * kz);
            out[6][l] = 0.5 * (qw * kz + qx * ky - qy * kx);
        }
        out
    }

    /// One extrapolated macro step of length `big_h` per lane: advances `y` in place and
    /// returns the error estimates (position error / length + rotation error, rad).
    fn gbs_step(&self, y: &mut Lanes<L>) -> [f64; L] {
        let y0 = *y;
        let f0 = self.rhs(&y0);
        let mut table: [Lanes<L>; SEQUENCE.len()] = [[[0.0; L]; 7]; SEQUENCE.len()];
        for (j, &steps) in SEQUENCE.iter().enumerate() {
            let h: [f64; L] = std::array::from_fn(|l| self.big_h[l] / steps as f64);
            let mut z0 = y0;
            let mut z1 = [[0.0; L]; 7];
            for k in 0..7 {
                for l in 0..L {
                    z1[k][l] = z0[k][l] + h[l] * f0[k][l];
                }
            }
            for _ in 1..steps {
                let f = self.rhs(&z1);
                let mut z2 = [[0.0; L]; 7];
                for k in 0..7 {
                    for l in 0..L {
                        z2[k][l] = z0[k][l] + 2.0 * h[l] * f[k][l];
                    }
                }
                z0 = z1;
                z1 = z2;
            }
            let f = self.rhs(&z1);
            for k in 0..7 {
                for l in 0..L {
                    table[j][k][l] = 0.5 * (z0[k][l] + z1[k][l] + h[l] * f[k][l]);
                }
            }
        }
        // Neville–Aitken extrapolation in h², in place: after pass k, table[j] (j ≥ k)
        // holds T_{j,k}
        let mut previous_diagonal = table[SEQUENCE.len() - 1];
        for k in 1..SEQUENCE.len() {
            for j in (k..SEQUENCE.len()).rev() {
                let ratio = SEQUENCE[j] as f64 / SEQUENCE[j - k] as f64;
                let denom = ratio * ratio - 1.0;
                for c in 0..7 {
                    for l in 0..L {
                        table[j][c][l] += (table[j][c][l] - table[j - 1][c][l]) / denom;
                    }
                }
            }
            if k == SEQUENCE.len() - 2 {
                previous_diagonal = table[SEQUENCE.len() - 1];
            }
        }
        let best = table[SEQUENCE.len() - 1];
        *y = best;
        std::array::from_fn(|l| {
            let mut err_pos: f64 = 0.0;
            let mut err_rot: f64 = 0.0;
            for c in 0..3 {
                err_pos = err_pos.max((best[c][l] - previous_diagonal[c][l]).abs());
            }
            for c in 3..7 {
                err_rot = err_rot.max((best[c][l] - previous_diagonal[c][l]).abs());
            }
            err_pos / self.length[l] + 2.0 * err_rot
        })
    }
}

impl Rod {
    /// A rod of `length` (m) with the given stiffnesses.
    pub fn new(length: f64, stiffness: &Stiffness) -> Self {
        Rod {
            length,
            inv_ea: 1.0 / stiffness.ea,
            inv_gj: 1.0 / stiffness.gj,
            inv_eiy: 1.0 / stiffness.eiy,
            inv_eiz: 1.0 / stiffness.eiz,
        }
    }
}
