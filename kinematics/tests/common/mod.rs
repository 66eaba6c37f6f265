//! The reference design, built independently of the geometry file.
// Every test binary, the bench and the example use a different part of it.
#![allow(dead_code, unused_imports)]

use flexfit_kinematics::{
    ArmParams, ArmSequence, HingeShift, LoadCorrection, MAX_TERMS, Manipulator, Pose,
};

mod f32_params;
mod hinges;
mod sequences;
pub use f32_params::manipulator_f32;
pub use hinges::*;
pub use sequences::*;

/// Azimuths of arms 1 … 6, degrees.
pub const AZIMUTH_DEG: [f64; 6] = [90.0, 30.0, 210.0, 150.0, 330.0, 270.0];
/// l1 … l6, m.
pub const LENGTHS: [f64; 6] = [9.75e-3, 12.5e-3, 14.75e-3, 14.75e-3, 12.5e-3, 9.75e-3];
/// Arm length, m.
pub const ARM: f64 = 74e-3;
/// Attachment radius, m.
pub const RADIUS: f64 = 25e-3;
/// Half-ranges of the workspace: x, y, z [m], a, b, c [rad].
pub const WORKSPACE: [f64; 6] = [2.5e-3, 2.5e-3, 0.5e-3, 45e-3, 45e-3, 10e-3];

pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub fn arm(i: usize, hinges: [HingeShift; 4]) -> ArmParams {
    let phi = AZIMUTH_DEG[i].to_radians();
    let (s, c) = phi.sin_cos();
    let p = [RADIUS * c, RADIUS * s, 0.0];
    let (x, z) = if i & 1 == 0 {
        ([c, s, 0.0], [0.0, 0.0, 1.0])
    } else {
        ([0.0, 0.0, 1.0], [-s, c, 0.0])
    };
    let y = cross(z, x);
    let b = [p[0] - ARM * z[0], p[1] - ARM * z[1], p[2] - ARM * z[2]];
    ArmParams {
        base: b,
        attach: p,
        frame: [x, y, z],
        base_frame: [x, y, z],
        lengths: LENGTHS,
        hinges,
        load_correction: LoadCorrection::NONE,
        sequence: ArmSequence::REFERENCE,
    }
}

/// The reference geometry with the hinges θ1, θ2, θ4, θ5 `hinges` on every arm.
pub fn with_hinges(hinges: [HingeShift; 4]) -> Manipulator {
    Manipulator {
        arms: core::array::from_fn(|i| arm(i, hinges)),
    }
}

/// The reference manipulator with pivot-shifting hinges.
pub fn reference() -> Manipulator {
    with_hinges([x_hinge(), y_hinge(), x_hinge(), y_hinge()])
}

/// The reference manipulator with ideal hinges (ε ≡ 0).
pub fn reference_ideal() -> Manipulator {
    with_hinges([HingeShift::IDEAL; 4])
}

/// The reference manipulator with the generated crate's degree-6 hinge fits
/// ([`tfch_x`], [`tfch_y`]).
pub fn reference_tfch() -> Manipulator {
    with_hinges([tfch_x(), tfch_y(), tfch_x(), tfch_y()])
}

/// `m` with the same degree-4 load correction on every arm, of the
/// size the fitter finds (≤ 0.3 µm over the workspace, scale s = 0.2 rad),
/// with coefficients that are not special in any way.
pub fn with_load_correction(m: &Manipulator) -> Manipulator {
    let mut out = *m;
    let mut s = LoadCorrection {
        degree: 4,
        inverse_scale: 1.0 / 0.2,
        ..LoadCorrection::NONE
    };
    for (k, c) in s.coefficients.iter_mut().enumerate() {
        *c = 3e-7 * (1.7 * k as f64 + 0.3).sin();
    }
    for a in &mut out.arms {
        a.load_correction = s;
    }
    out
}

/// A pose from fractions u ∈ [−1, 1]⁶ of the workspace half-ranges.
pub fn workspace_pose(u: [f64; 6]) -> Pose {
    Pose::from_array(core::array::from_fn(|k| u[k] * WORKSPACE[k]))
}

/// `n` workspace poses from a xorshift64 stream started at `seed`: a fixed
/// set without any dependency, the same in the tests, the bench and the
/// example.
pub fn xorshift_poses(n: usize, seed: u64) -> Vec<Pose> {
    let mut state = seed;
    (0..n)
        .map(|_| {
            Pose::from_array(core::array::from_fn(|k| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                WORKSPACE[k] * (2.0 * (state >> 11) as f64 / (1u64 << 53) as f64 - 1.0)
            }))
        })
        .collect()
}

/// The bench's and the example's 64 poses, so that the instruction counts are
/// of the calls the bench times.
pub fn bench_poses() -> Vec<Pose> {
    xorshift_poses(64, 0x9e37_79b9_7f4a_7c15)
}

/// `n` workspace poses: the 64 corners of the workspace (where the angles are
/// largest), then random ones drawn from `rng`.
pub fn corners_then_random(n: u32, rng: &mut Rng) -> impl Iterator<Item = Pose> + '_ {
    (0..n).map(move |i| {
        let u: [f64; 6] = if i < 64 {
            core::array::from_fn(|k| if (i >> k) & 1 == 1 { 1.0 } else { -1.0 })
        } else {
            core::array::from_fn(|_| rng.sym())
        };
        workspace_pose(u)
    })
}

/// Asserts |actual − expected| ≤ rel · max(|expected|, floor): a relative
/// tolerance that becomes absolute (rel · floor) near zero; `what` names the
/// case.
#[track_caller]
pub fn assert_near(
    actual: f64,
    expected: f64,
    rel: f64,
    floor: f64,
    what: impl core::fmt::Display,
) {
    assert!(
        (actual - expected).abs() <= rel * expected.abs().max(floor),
        "{what}: {actual} vs {expected}"
    );
}

/// Uniform samples for sweeps outside proptest, from the host crates' seeded
/// generator (ChaCha8, the same stream for a seed on every platform).
pub struct Rng(rand_chacha::ChaCha8Rng);

impl Rng {
    /// The generator seeded with `seed`.
    pub fn new(seed: u64) -> Rng {
        use rand::SeedableRng;
        Rng(rand_chacha::ChaCha8Rng::seed_from_u64(seed))
    }

    /// Uniform in [−1, 1].
    pub fn sym(&mut self) -> f64 {
        use rand::RngExt;
        self.0.random_range(-1.0..=1.0)
    }
}

/// 4×4 homogeneous transforms, written out here so that the tests check the
/// crate's chain against an independent product (row-major).
pub type M4 = [[f64; 4]; 4];

pub fn mat4_mul(a: &M4, b: &M4) -> M4 {
    let mut c = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            for k in 0..4 {
                c[i][j] += a[i][k] * b[k][j];
            }
        }
    }
    c
}

pub fn trans(v: [f64; 3]) -> M4 {
    [
        [1.0, 0.0, 0.0, v[0]],
        [0.0, 1.0, 0.0, v[1]],
        [0.0, 0.0, 1.0, v[2]],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

pub fn tz(l: f64) -> M4 {
    trans([0.0, 0.0, l])
}

pub fn rx(t: f64) -> M4 {
    let (s, c) = t.sin_cos();
    [
        [1.0, 0.0, 0.0, 0.0],
        [0.0, c, -s, 0.0],
        [0.0, s, c, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

pub fn ry(t: f64) -> M4 {
    let (s, c) = t.sin_cos();
    [
        [c, 0.0, s, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [-s, 0.0, c, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

pub fn rz(t: f64) -> M4 {
    let (s, c) = t.sin_cos();
    [
        [c, -s, 0.0, 0.0],
        [s, c, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// Polynomial Σ c_i θ^i, naive powers (not Horner, to be independent).
pub fn poly(c: &[f64], degree: usize, t: f64) -> f64 {
    (0..=degree).map(|i| c[i] * t.powi(i as i32)).sum()
}

/// The arm's chain T(q) = [R, b] Tz(r+l1) X1 Tz(l2) Y2 Tz(l3) Rz3 Tz(l4) X4
/// Tz(l5) Y5 Tz(l6) [Rᵀ, −Rᵀp], with X(θ) = Trans(ε(θ)) Rx(θ) and
/// Y(θ) = Trans(ε(θ)) Ry(θ) when `shift`.
pub fn chain_4x4(arm: &ArmParams, shift: bool, q: &[f64; 6]) -> M4 {
    let f = &arm.frame;
    let fb = &arm.base_frame;
    let base: M4 = [
        [fb[0][0], fb[1][0], fb[2][0], arm.base[0]],
        [fb[0][1], fb[1][1], fb[2][1], arm.base[1]],
        [fb[0][2], fb[1][2], fb[2][2], arm.base[2]],
        [0.0, 0.0, 0.0, 1.0],
    ];
    // [R_aᵀ, −R_aᵀ p]: rows of R_aᵀ are the frame columns.
    let rtp: [f64; 3] =
        core::array::from_fn(|k| -(0..3).map(|j| f[k][j] * arm.attach[j]).sum::<f64>());
    let end: M4 = [
        [f[0][0], f[0][1], f[0][2], rtp[0]],
        [f[1][0], f[1][1], f[1][2], rtp[1]],
        [f[2][0], f[2][1], f[2][2], rtp[2]],
        [0.0, 0.0, 0.0, 1.0],
    ];
    let eps = |h: usize, t: f64| -> M4 {
        if !shift {
            return trans([0.0; 3]);
        }
        let hs = &arm.hinges[h];
        trans(core::array::from_fn(|k| {
            poly(&hs.coefficients[k], hs.degree, t)
        }))
    };
    let l = &arm.lengths;
    let factors = [
        base,
        tz(q[0] + l[0]),
        eps(0, q[1]),
        rx(q[1]),
        tz(l[1]),
        eps(1, q[2]),
        ry(q[2]),
        tz(l[2]),
        rz(q[3]),
        tz(l[3]),
        eps(2, q[4]),
        rx(q[4]),
        tz(l[4]),
        eps(3, q[5]),
        ry(q[5]),
        tz(l[5]),
        end,
    ];
    factors
        .iter()
        .skip(1)
        .fold(factors[0], |acc, m| mat4_mul(&acc, m))
}

/// The mirror transform of a pose, from the paper's eq. 6–7 written out.
pub fn pose_4x4(p: &Pose) -> M4 {
    let l1 = (p.a / 2.0).sin();
    let l2 = (p.b / 2.0).sin();
    let l3 = (p.c / 2.0).sin();
    let l0 = (1.0 - l1 * l1 - l2 * l2 - l3 * l3).sqrt();
    [
        [
            1.0 - 2.0 * (l2 * l2 + l3 * l3),
            2.0 * (l1 * l2 - l0 * l3),
            2.0 * (l1 * l3 + l0 * l2),
            p.x,
        ],
        [
            2.0 * (l1 * l2 + l0 * l3),
            1.0 - 2.0 * (l1 * l1 + l3 * l3),
            2.0 * (l2 * l3 - l0 * l1),
            p.y,
        ],
        [
            2.0 * (l1 * l3 - l0 * l2),
            2.0 * (l2 * l3 + l0 * l1),
            1.0 - 2.0 * (l1 * l1 + l2 * l2),
            p.z,
        ],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// Largest |a − b| over the top three rows.
pub fn max_diff(a: &M4, b: &M4) -> (f64, f64) {
    let mut rot: f64 = 0.0;
    let mut pos: f64 = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            rot = rot.max((a[i][j] - b[i][j]).abs());
        }
        pos = pos.max((a[i][3] - b[i][3]).abs());
    }
    (pos, rot)
}
