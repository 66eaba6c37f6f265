//! Independent reference solutions ("oracle") for the flexfit beam solver.
//!
//! Test files include this module with `mod oracle;`. It shares no code with
//! the solver and deliberately uses different numerical methods:
//!
//! * the rod equations are integrated as ODEs in arc length with an
//!   adaptive explicit Runge–Kutta method of order 8 (Dormand–Prince
//!   DOP853, implemented here from the published tableau) at tolerances of
//!   about 1e-14 on a non-dimensionalised state;
//! * the boundary-value problems are solved by shooting: in the plane from
//!   the free end on the tip angle (Brent's method; the classical shooting
//!   on θ'(0) from the root is kept as a cross-check), in 3-D from the root
//!   on the root moment (Newton with a finite-difference Jacobian inside a
//!   load continuation);
//! * the inextensible planar elastica is additionally solved in closed form
//!   with Legendre elliptic integrals (Carlson's symmetric forms), giving a
//!   second oracle that shares only the 1-D root finder with the first.
//!
//! # Conventions (all SI units, `f64`)
//!
//! * The rod of length `l` [m] is clamped at `s = 0` at the origin with its
//!   material frame equal to the global frame: local x (tangent) = global x,
//!   local y = global y, local z = global z.
//! * Stiffnesses: `ea` [N] axial, `gj` [N·m²] torsion about local x,
//!   `eiy`/`eiz` [N·m²] bending about local y/z. `ea = f64::INFINITY` gives
//!   the inextensible rod.
//! * Loads at the tip `s = l` are *dead*: a force `f` [N] and a moment `m`
//!   [N·m] with fixed global directions.
//! * The internal force n(s) and moment m(s) are those that the part beyond
//!   `s` exerts on the part before `s`; so n ≡ f, m(l) = m and
//!   m(s) = m + (r(l) − r(s)) × f.
//! * Material curvature κ = diag(GJ, EIy, EIz)⁻¹ Rᵀ m, R' = R·hat(κ), and
//!   r' = (1 + N/EA)·R·e1 with N = (Rᵀ n)·e1 (Kirchhoff rod: extensible,
//!   unshearable, linear elastic).
//!
//! The public functions panic (with a message saying why) on invalid input
//! or if a solve fails; an oracle that silently returned a wrong number
//! would be worse than one that stops the test.
#![allow(dead_code)]

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

// ---------------------------------------------------------------------------
// Tolerances
// ---------------------------------------------------------------------------

/// Relative tolerance of the ODE integrations. All states are
/// non-dimensionalised (lengths by L, moments by EI/L), so the absolute
/// tolerance is this value times each component's natural scale (1 for
/// the 3-D rod; load-dependent for the planar elastica, see
/// `planar_shoot_from_tip`). DOP853 with local extrapolation delivers
/// global errors of the order of this value on the problems below
/// (checked in the self-tests).
pub const ODE_TOL: f64 = 1e-14;

// ---------------------------------------------------------------------------
// Small vector helpers (plain arrays; no dependency on the solver's types)
// ---------------------------------------------------------------------------

fn dot3(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn scale3(a: [f64; 3], k: f64) -> [f64; 3] {
    [a[0] * k, a[1] * k, a[2] * k]
}

fn add3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn sub3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn norm3(a: [f64; 3]) -> f64 {
    dot3(a, a).sqrt()
}

fn max_abs3(a: [f64; 3]) -> f64 {
    a[0].abs().max(a[1].abs()).max(a[2].abs())
}

/// Product of 3×3 matrices stored row-major (`a[row][col]`).
pub fn mat3_mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut c = [[0.0; 3]; 3];
    for (i, row) in c.iter_mut().enumerate() {
        for (j, cij) in row.iter_mut().enumerate() {
            *cij = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

/// Largest absolute element-wise difference of two 3×3 matrices.
pub fn mat3_max_abs_diff(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> f64 {
    let mut d: f64 = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            d = d.max((a[i][j] - b[i][j]).abs());
        }
    }
    d
}

/// Rotation matrix of a right-handed rotation by `angle` [rad] about
/// `axis` (need not be normalised; a zero axis gives the identity).
/// Rodrigues' formula.
pub fn rotation_about(axis: [f64; 3], angle: f64) -> [[f64; 3]; 3] {
    let n = norm3(axis);
    if n == 0.0 {
        return [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    }
    let [x, y, z] = scale3(axis, 1.0 / n);
    let (s, c) = angle.sin_cos();
    // 1 − cos written as 2 sin²(θ/2) so small angles keep full precision.
    let v = 2.0 * (0.5 * angle).sin().powi(2);
    [
        [c + x * x * v, x * y * v - z * s, x * z * v + y * s],
        [y * x * v + z * s, c + y * y * v, y * z * v - x * s],
        [z * x * v - y * s, z * y * v + x * s, c + z * z * v],
    ]
}

/// Rotation vector (axis × angle, angle in [0, π]) of a rotation matrix.
/// Accurate away from angle = π, which is all the self-tests need.
pub fn rotation_vector(r: &[[f64; 3]; 3]) -> [f64; 3] {
    let w = [r[2][1] - r[1][2], r[0][2] - r[2][0], r[1][0] - r[0][1]];
    let s = 0.5 * norm3(w); // sin θ
    let c = 0.5 * (r[0][0] + r[1][1] + r[2][2] - 1.0); // cos θ
    let theta = s.atan2(c);
    if s < 1e-300 {
        return [0.0; 3];
    }
    scale3(w, 0.5 * theta / s)
}

/// Rotation matrix of the quaternion `[w, x, y, z]`, which need not be
/// normalised (the formula divides by |q|², so R is exactly orthogonal for
/// exact arithmetic whatever the norm drift of the integrated quaternion).
fn quat_to_matrix(q: &[f64]) -> [[f64; 3]; 3] {
    let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
    let n2 = w * w + x * x + y * y + z * z;
    let s = 2.0 / n2;
    [
        [
            1.0 - s * (y * y + z * z),
            s * (x * y - w * z),
            s * (x * z + w * y),
        ],
        [
            s * (x * y + w * z),
            1.0 - s * (x * x + z * z),
            s * (y * z - w * x),
        ],
        [
            s * (x * z - w * y),
            s * (y * z + w * x),
            1.0 - s * (x * x + y * y),
        ],
    ]
}

// ---------------------------------------------------------------------------
// Adaptive Runge–Kutta integrator: Dormand–Prince 8(5,3), "DOP853"
// ---------------------------------------------------------------------------

/// Butcher tableau of DOP853 (Hairer, Nørsett & Wanner, *Solving Ordinary
/// Differential Equations I*, 2nd ed.; coefficients as published with the
/// authors' DOP853 code). Only the 12 stages of the basic step are needed;
/// the dense-output stages are not used.
#[allow(clippy::excessive_precision)]
mod dop853_tableau {
    pub const C: [f64; 12] = [
        0.0,
        0.526001519587677318785587544488e-01,
        0.789002279381515978178381316732e-01,
        0.118350341907227396726757197510,
        0.281649658092772603273242802490,
        0.333333333333333333333333333333,
        0.25,
        0.307692307692307692307692307692,
        0.651282051282051282051282051282,
        0.6,
        0.857142857142857142857142857142,
        1.0,
    ];

    /// Lower-triangular stage matrix, `A[i][j]` for `j < i`.
    pub const A: [[f64; 12]; 12] = [
        [0.0; 12],
        [
            5.26001519587677318785587544488e-2,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
        ],
        [
            1.97250569845378994544595329183e-2,
            5.91751709536136983633785987549e-2,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
        ],
        [
            2.95875854768068491816892993775e-2,
            0.0,
            8.87627564304205475450678981324e-2,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
        ],
        [
            2.41365134159266685502369798665e-1,
            0.0,
            -8.84549479328286085344864962717e-1,
            9.24834003261792003115737966543e-1,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
        ],
        [
            3.7037037037037037037037037037e-2,
            0.0,
            0.0,
            1.70828608729473871279604482173e-1,
            1.25467687566822425016691814123e-1,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
        ],
        [
            3.7109375e-2,
            0.0,
            0.0,
            1.70252211019544039314978060272e-1,
            6.02165389804559606850219397283e-2,
            -1.7578125e-2,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
        ],
        [
            3.70920001185047927108779319836e-2,
            0.0,
            0.0,
            1.70383925712239993810214054705e-1,
            1.07262030446373284651809199168e-1,
            -1.53194377486244017527936158236e-2,
            8.27378916381402288758473766002e-3,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
        ],
        [
            6.24110958716075717114429577812e-1,
            0.0,
            0.0,
            -3.36089262944694129406857109825,
            -8.68219346841726006818189891453e-1,
            2.75920996994467083049415600797e1,
            2.01540675504778934086186788979e1,
            -4.34898841810699588477366255144e1,
            0.0,
            0.0,
            0.0,
            0.0,
        ],
        [
            4.77662536438264365890433908527e-1,
            0.0,
            0.0,
            -2.48811461997166764192642586468,
            -5.90290826836842996371446475743e-1,
            2.12300514481811942347288949897e1,
            1.52792336328824235832596922938e1,
            -3.32882109689848629194453265587e1,
            -2.03312017085086261358222928593e-2,
            0.0,
            0.0,
            0.0,
        ],
        [
            -9.3714243008598732571704021658e-1,
            0.0,
            0.0,
            5.18637242884406370830023853209,
            1.09143734899672957818500254654,
            -8.14978701074692612513997267357,
            -1.85200656599969598641566180701e1,
            2.27394870993505042818970056734e1,
            2.49360555267965238987089396762,
            -3.0467644718982195003823669022,
            0.0,
            0.0,
        ],
        [
            2.27331014751653820792359768449,
            0.0,
            0.0,
            -1.05344954667372501984066689879e1,
            -2.00087205822486249909675718444,
            -1.79589318631187989172765950534e1,
            2.79488845294199600508499808837e1,
            -2.85899827713502369474065508674,
            -8.87285693353062954433549289258,
            1.23605671757943030647266201528e1,
            6.43392746015763530355970484046e-1,
            0.0,
        ],
    ];

    /// 8th-order weights.
    pub const B: [f64; 12] = [
        5.42937341165687622380535766363e-2,
        0.0,
        0.0,
        0.0,
        0.0,
        4.45031289275240888144113950566,
        1.89151789931450038304281599044,
        -5.8012039600105847814672114227,
        3.1116436695781989440891606237e-1,
        -1.52160949662516078556178806805e-1,
        2.01365400804030348374776537501e-1,
        4.47106157277725905176885569043e-2,
    ];

    /// Weights of the 3rd-order error estimate (B minus the 3rd-order
    /// weights).
    pub const E3: [f64; 12] = [
        B[0] - 0.244094488188976377952755905512,
        0.0,
        0.0,
        0.0,
        0.0,
        B[5],
        B[6],
        B[7],
        B[8] - 0.733846688281611857341361741547,
        B[9],
        B[10],
        B[11] - 0.220588235294117647058823529412e-1,
    ];

    /// Weights of the 5th-order error estimate.
    pub const E5: [f64; 12] = [
        0.1312004499419488073250102996e-1,
        0.0,
        0.0,
        0.0,
        0.0,
        -0.1225156446376204440720569753e1,
        -0.4957589496572501915214079952,
        0.1664377182454986536961530415e1,
        -0.3503288487499736816886487290,
        0.3341791187130174790297318841,
        0.8192320648511571246570742613e-1,
        -0.2235530786388629525884427845e-1,
    ];
}

/// Counters of one adaptive integration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct IntegrationStats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected (retried) steps.
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub evaluations: usize,
}

/// Why an integration gave up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum IntegrationError {
    /// The step size fell below the round-off limit at this abscissa.
    StepSizeUnderflow(f64),
    /// More than the allowed number of steps.
    TooManySteps,
    /// The right-hand side returned a non-finite value.
    NonFinite(f64),
}

/// Maximum number of accepted steps per integration; a sane rod problem
/// needs a few hundred at most, so hitting this means a runaway iterate.
const MAX_STEPS: usize = 200_000;

/// Integrates `y' = f(s, y)` from `s0` to `s1` (either direction) with the
/// adaptive DOP853 method, controlling the mixed error
/// `|err_i| ≤ atol_i + rtol·|y_i|` per component. `on_step(s, y)` is called
/// after every accepted step (including the last one, at exactly `s1`).
///
/// The solution update is accumulated with Kahan compensation so that the
/// round-off over many steps stays at the 1e-16 level.
pub fn integrate_dop853<const N: usize, F, O>(
    mut f: F,
    s0: f64,
    s1: f64,
    y0: [f64; N],
    rtol: f64,
    atol: [f64; N],
    mut on_step: O,
) -> Result<([f64; N], IntegrationStats), IntegrationError>
where
    F: FnMut(f64, &[f64; N]) -> [f64; N],
    O: FnMut(f64, &[f64; N]),
{
    use dop853_tableau::{A, B, C, E3, E5};

    let mut stats = IntegrationStats::default();
    let span = s1 - s0;
    if span == 0.0 {
        return Ok((y0, stats));
    }
    let dir = span.signum();
    let mut s = s0;
    let mut y = y0;
    let mut comp = [0.0; N];
    let mut k0 = f(s, &y);
    stats.evaluations += 1;
    if k0.iter().any(|v| !v.is_finite()) {
        return Err(IntegrationError::NonFinite(s));
    }

    let weight =
        |y: &[f64; N], yn: &[f64; N], i: usize| atol[i] + rtol * y[i].abs().max(yn[i].abs());
    let rms = |v: &[f64; N], y: &[f64; N]| -> f64 {
        (v.iter()
            .enumerate()
            .map(|(i, vi)| (vi / weight(y, y, i)).powi(2))
            .sum::<f64>()
            / N as f64)
            .sqrt()
    };

    // Initial step size: Hairer's heuristic (HNW I, II.4), which makes a
    // first Euler-based guess of the local error.
    let mut h = {
        let d0 = rms(&y, &y);
        let d1 = rms(&k0, &y);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6 * span.abs()
        } else {
            (0.01 * d0 / d1).min(span.abs())
        };
        let mut y1 = y;
        for i in 0..N {
            y1[i] += dir * h0 * k0[i];
        }
        let f1 = f(s + dir * h0, &y1);
        stats.evaluations += 1;
        let mut df = [0.0; N];
        for i in 0..N {
            df[i] = f1[i] - k0[i];
        }
        let d2 = rms(&df, &y) / h0;
        let dm = d1.max(d2);
        let h1 = if dm <= 1e-15 {
            (1e-6 * span.abs()).max(h0 * 1e-3)
        } else {
            (0.01 / dm).powf(1.0 / 8.0)
        };
        let h = (100.0 * h0).min(h1).min(span.abs());
        // Components that start at zero with a tiny absolute tolerance can
        // make the heuristic return 0 (or NaN); the controller recovers from
        // a too-large first step by rejection, but not from a zero one.
        if h.is_finite() {
            h.max(1e-12 * span.abs())
        } else {
            1e-6 * span.abs()
        }
    };

    let h_min_rel = 16.0 * f64::EPSILON;
    let mut last_rejected = false;
    loop {
        let remaining = (s1 - s).abs();
        let last = h >= remaining;
        if last {
            h = remaining;
        }
        let hs = dir * h;

        let mut k = [[0.0; N]; 12];
        k[0] = k0;
        for i in 1..12 {
            let mut yi = y;
            for (c, yic) in yi.iter_mut().enumerate() {
                let mut acc = 0.0;
                for j in 0..i {
                    acc += A[i][j] * k[j][c];
                }
                *yic += hs * acc;
            }
            k[i] = f(s + C[i] * hs, &yi);
        }
        stats.evaluations += 11;

        let mut dy = [0.0; N];
        let mut y_new = [0.0; N];
        let mut e5sq = 0.0;
        let mut e3sq = 0.0;
        for c in 0..N {
            let (mut b, mut e5, mut e3) = (0.0, 0.0, 0.0);
            for i in 0..12 {
                b += B[i] * k[i][c];
                e5 += E5[i] * k[i][c];
                e3 += E3[i] * k[i][c];
            }
            dy[c] = hs * b;
            y_new[c] = y[c] + dy[c];
            let w = weight(&y, &y_new, c);
            e5sq += (e5 / w).powi(2);
            e3sq += (e3 / w).powi(2);
        }
        // DOP853's combined error estimate: the 5th-order estimate, damped
        // by the 3rd-order one where the latter is large (HNW I, II.10).
        let err = if e5sq == 0.0 && e3sq == 0.0 {
            0.0
        } else {
            h * e5sq / ((e5sq + 0.01 * e3sq) * N as f64).sqrt()
        };

        if err.is_finite() && err <= 1.0 {
            for c in 0..N {
                let yc = dy[c] - comp[c];
                let t = y[c] + yc;
                comp[c] = (t - y[c]) - yc;
                y[c] = t;
            }
            s = if last { s1 } else { s + hs };
            k0 = f(s, &y);
            stats.evaluations += 1;
            stats.accepted += 1;
            if k0.iter().any(|v| !v.is_finite()) {
                return Err(IntegrationError::NonFinite(s));
            }
            on_step(s, &y);
            if last {
                return Ok((y, stats));
            }
            if stats.accepted > MAX_STEPS {
                return Err(IntegrationError::TooManySteps);
            }
            let mut fac = if err == 0.0 {
                10.0
            } else {
                (0.9 * err.powf(-1.0 / 8.0)).clamp(0.2, 10.0)
            };
            if last_rejected {
                fac = fac.min(1.0);
            }
            h *= fac;
            last_rejected = false;
        } else {
            stats.rejected += 1;
            let fac = if err.is_finite() {
                (0.9 * err.powf(-1.0 / 8.0)).max(0.2)
            } else {
                0.2
            };
            h *= fac;
            last_rejected = true;
            if h < h_min_rel * s.abs().max(span.abs()) {
                return Err(IntegrationError::StepSizeUnderflow(s));
            }
        }
    }
}

// ---------------------------------------------------------------------------
// Scalar root finding (Brent 1973)
// ---------------------------------------------------------------------------

/// Finds a root of `f` in the bracket `[a, b]` (`f(a)·f(b) ≤ 0` required)
/// by Brent's method (inverse quadratic interpolation safeguarded by
/// bisection). Converges to within `xtol + 4ε|x|`. Returns `None` if the
/// bracket is invalid or the iteration count is exhausted.
fn brent<F: FnMut(f64) -> f64>(mut f: F, mut a: f64, mut b: f64, xtol: f64) -> Option<f64> {
    let mut fa = f(a);
    let mut fb = f(b);
    if fa == 0.0 {
        return Some(a);
    }
    if fb == 0.0 {
        return Some(b);
    }
    if fa.signum() == fb.signum() || !fa.is_finite() || !fb.is_finite() {
        return None;
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..300 {
        if fb.signum() == fc.signum() {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol1 = 2.0 * f64::EPSILON * b.abs() + 0.5 * xtol;
        let xm = 0.5 * (c - b);
        if xm.abs() <= tol1 || fb == 0.0 {
            return Some(b);
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * xm * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * xm * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            }
            p = p.abs();
            let min1 = 3.0 * xm * q - (tol1 * q).abs();
            let min2 = (e * q).abs();
            if 2.0 * p < min1.min(min2) {
                e = d;
                d = p / q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol1 { d } else { tol1.copysign(xm) };
        fb = f(b);
        if !fb.is_finite() {
            return None;
        }
    }
    None
}

// ---------------------------------------------------------------------------
// 1. Planar elastica under a transverse dead tip force (ODE shooting)
// ---------------------------------------------------------------------------

/// Full result of [`planar_elastica_tip_load_solution`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanarElasticaSolution {
    /// Tip shortening `L − x_tip` [m] (positive when the tip moves back
    /// toward the root; can be slightly negative for an extensible rod at
    /// small load, where stretching outweighs the bending shortening).
    pub u: f64,
    /// Transverse tip displacement `y_tip` [m], positive in the load
    /// direction.
    pub v: f64,
    /// Tip rotation θ(L) [rad], positive toward the load.
    pub phi: f64,
    /// Root curvature θ'(0) [1/m] (signed like `phi`); EI·θ'(0) is the
    /// root bending moment.
    pub root_curvature: f64,
    /// |H(L) − H(0)| / H(L) for the exact first integral
    /// H = θ'²/2 + (PL²/EI)(sin θ + (P/2EA) sin² θ) (in units of 1/L²):
    /// a measure of the integration error.
    pub first_integral_defect: f64,
    /// |EI θ'(0) − P x_tip| / (EI θ'(0)): the global moment balance about
    /// the root, another measure of the integration error.
    pub moment_balance_defect: f64,
}

fn check_planar_input(l: f64, ei: f64, ea: f64, p: f64) {
    assert!(l > 0.0 && l.is_finite(), "planar elastica: bad length {l}");
    assert!(ei > 0.0 && ei.is_finite(), "planar elastica: bad EI {ei}");
    assert!(ea > 0.0, "planar elastica: bad EA {ea}");
    assert!(p.is_finite(), "planar elastica: bad load {p}");
}

/// Planar elastica of a cantilever clamped at the origin along +x and
/// loaded at the tip by a dead force of magnitude `p` [N] in the +y
/// direction (perpendicular to the undeformed axis; `p < 0` loads in −y).
///
/// Arguments: length `l` [m], bending stiffness `ei` [N·m²], axial
/// stiffness `ea` [N] (`f64::INFINITY` for the inextensible elastica).
///
/// Returns `(u, v, phi)`: the tip shortening `u = L − x_tip` [m] (positive
/// = the tip moves back toward the root, whatever the sign of `p`), the
/// transverse tip displacement `v = y_tip` [m] (same sign as `p`), and the
/// tip rotation `phi = θ(L)` [rad] (same sign as `p`, |phi| < π/2).
///
/// Method: with θ(s) the tangent angle and N = P sin θ the axial force,
/// EI θ'' = −P (1 + N/EA) cos θ, x' = (1 + N/EA) cos θ,
/// y' = (1 + N/EA) sin θ, θ(0) = 0, θ'(L) = 0. The BVP is solved by
/// shooting from the free end on the tip angle (Brent's method), with
/// DOP853 at tolerance [`ODE_TOL`] integrating toward the root; the
/// tangent is carried as the unit vector (cos θ, sin θ), and the tip angle
/// is parametrised by φ itself below π/4 and by π/2 − φ above, so both
/// tiny loads (θ → 0) and huge loads (θ → π/2, where the solution hugs
/// the separatrix of the pendulum equation) keep full relative precision.
/// (Shooting on θ'(0) from the root, see
/// [`planar_elastica_tip_load_root_shooting`], loses about
/// sqrt(PL²/EI)/ln 10 digits.) Accuracy about 1e-13 relative for
/// 1e-8 ≤ PL²/EI ≤ 1e3 (see the self-tests).
///
/// # Panics
/// On non-positive `l`, `ei`, `ea` or non-finite `p`.
pub fn planar_elastica_tip_load(l: f64, ei: f64, ea: f64, p: f64) -> (f64, f64, f64) {
    let s = planar_elastica_tip_load_solution(l, ei, ea, p);
    (s.u, s.v, s.phi)
}

/// How the unknown tip angle is parametrised.
#[derive(Clone, Copy, Debug)]
enum TipAngle {
    /// φ itself (used for φ ≤ π/4).
    Phi(f64),
    /// δ = π/2 − φ (used for φ ≥ π/4), so that cos φ = sin δ stays exact.
    Delta(f64),
}

impl TipAngle {
    /// (cos φ, sin φ) without cancellation.
    fn tangent(self) -> (f64, f64) {
        match self {
            TipAngle::Phi(phi) => {
                let (s, c) = phi.sin_cos();
                (c, s)
            }
            TipAngle::Delta(delta) => delta.sin_cos(),
        }
    }

    fn phi(self) -> f64 {
        match self {
            TipAngle::Phi(phi) => phi,
            TipAngle::Delta(delta) => FRAC_PI_2 - delta,
        }
    }
}

/// Integrates the non-dimensional planar elastica from the tip (σ = 0) to
/// the root (σ = 1), σ = 1 − s/L, for load parameter `lam` = PL²/EI,
/// `eps` = P/EA and the given tip angle. State:
/// `[cos θ, sin θ, θ', x_tip − x, y_tip − y, σ − (x_tip − x)]` (the last
/// one is the shortening, integrated directly so it never cancels).
/// Returns the root state and the smallest sin θ seen at any step end.
fn planar_shoot_from_tip(lam: f64, eps: f64, tip: TipAngle) -> ([f64; 6], f64) {
    let (c0, s0) = tip.tangent();
    let rhs = |_sigma: f64, z: &[f64; 6]| -> [f64; 6] {
        let n = z[0].hypot(z[1]);
        let (c, s) = (z[0] / n, z[1] / n);
        let stretch = 1.0 + eps * s;
        // 1 − cos θ without cancellation for small θ.
        let one_minus_c = if c > 0.0 { s * s / (1.0 + c) } else { 1.0 - c };
        [
            z[2] * z[1],
            -z[2] * z[0],
            lam * stretch * c,
            stretch * c,
            stretch * s,
            one_minus_c - eps * s * c,
        ]
    };
    // Absolute tolerances scaled to each component's natural size near the
    // tip, so the controller keeps relative accuracy where cos θ (large
    // loads) or sin θ (small loads) is tiny; the floor only avoids 0/0.
    let scales = [c0, s0, lam * c0, 1.0, s0, s0 * s0];
    let atol = scales.map(|a| ODE_TOL * a.max(1e-300));
    let mut min_sin = f64::INFINITY;
    let (z, _) = integrate_dop853(
        rhs,
        0.0,
        1.0,
        [c0, s0, 0.0, 0.0, 0.0, 0.0],
        ODE_TOL,
        atol,
        |_, z| min_sin = min_sin.min(z[1] / z[0].hypot(z[1])),
    )
    .unwrap_or_else(|e| panic!("planar elastica: integration failed: {e:?}"));
    (z, min_sin)
}

/// As [`planar_elastica_tip_load`], with the root curvature and two
/// accuracy diagnostics.
pub fn planar_elastica_tip_load_solution(
    l: f64,
    ei: f64,
    ea: f64,
    p: f64,
) -> PlanarElasticaSolution {
    check_planar_input(l, ei, ea, p);
    if p == 0.0 {
        return PlanarElasticaSolution {
            u: 0.0,
            v: 0.0,
            phi: 0.0,
            root_curvature: 0.0,
            first_integral_defect: 0.0,
            moment_balance_defect: 0.0,
        };
    }
    // The problem is odd in p (mirror about the x axis); solve for |p|.
    let sign = p.signum();
    let p = p.abs();
    let lam = p * l * l / ei; // load parameter PL²/EI
    let eps = p / ea; // axial strain per unit sin θ (0 if inextensible)

    // Shooting residual: sin θ at the root. Walking from the tip toward the
    // root, θ decreases monotonically through the first half swing of the
    // pendulum. Using the smallest sin θ seen at any step end (not just
    // the value at the root) classifies every tip angle whose trajectory
    // already crossed θ = 0 before the root as "too small", even if it
    // swung past −π; so the residual's sign is monotone in φ and the only
    // root in (0, π/2) is the fundamental solution. Near that root the
    // value is the smooth sin θ(0).
    let g = |tip: TipAngle| planar_shoot_from_tip(lam, eps, tip).1;
    // φ = 0 gives a negative residual and φ = π/2 (θ ≡ π/2, an exact
    // equilibrium) a positive one; split the bracket at π/4 to pick the
    // well-conditioned parametrisation.
    let tip = if g(TipAngle::Phi(FRAC_PI_4)) >= 0.0 {
        let phi = brent(|x| g(TipAngle::Phi(x)), 0.0, FRAC_PI_4, 0.0)
            .expect("planar elastica: no root for φ ≤ π/4");
        TipAngle::Phi(phi)
    } else {
        let delta = brent(|x| g(TipAngle::Delta(x)), 0.0, FRAC_PI_4, 0.0)
            .expect("planar elastica: no root for φ ≥ π/4");
        TipAngle::Delta(delta)
    };
    let (z, _) = planar_shoot_from_tip(lam, eps, tip);
    let (_, s_tip) = tip.tangent();
    let s_root = z[1] / z[0].hypot(z[1]);
    let (kappa_root, x_tip, y_tip, shortening) = (z[2], z[3], z[4], z[5]);
    let h_tip = lam * (s_tip + 0.5 * eps * s_tip * s_tip);
    let h_root = 0.5 * kappa_root * kappa_root + lam * (s_root + 0.5 * eps * s_root * s_root);
    PlanarElasticaSolution {
        u: l * shortening,
        v: sign * l * y_tip,
        phi: sign * tip.phi(),
        root_curvature: sign * kappa_root / l,
        first_integral_defect: (h_tip - h_root).abs() / h_tip,
        moment_balance_defect: (kappa_root - lam * x_tip).abs() / kappa_root,
    }
}

/// The same problem and return convention as [`planar_elastica_tip_load`],
/// solved the classical way: θ(s) integrated from the root and shooting on
/// θ'(0) (Brent's method) until θ'(L) = 0. Kept as an independent
/// cross-check of the extensible case (the closed form covers only
/// EA = ∞). Near the separatrix this formulation amplifies round-off in
/// θ'(0) by about exp(sqrt(PL²/EI)), so use it only for PL²/EI ≲ 50
/// (accuracy then about 1e-13 relative).
pub fn planar_elastica_tip_load_root_shooting(l: f64, ei: f64, ea: f64, p: f64) -> (f64, f64, f64) {
    check_planar_input(l, ei, ea, p);
    if p == 0.0 {
        return (0.0, 0.0, 0.0);
    }
    let sign = p.signum();
    let p = p.abs();
    let lam = p * l * l / ei;
    let eps = p / ea;
    // State [θ, θ', s − x, y] in s̃ = s/L.
    let rhs = |_s: f64, y: &[f64; 4]| -> [f64; 4] {
        let (sin_t, cos_t) = y[0].sin_cos();
        let stretch = 1.0 + eps * sin_t;
        [
            y[1],
            -lam * stretch * cos_t,
            2.0 * (0.5 * y[0]).sin().powi(2) - eps * sin_t * cos_t,
            stretch * sin_t,
        ]
    };
    let atol = [1.0, lam, lam * lam, lam].map(|a| ODE_TOL * a.min(1.0));
    // Residual: the smallest θ' at any step end (θ' decreases monotonically
    // while θ < π/2), which makes higher-mode shots count as "κ0 too small".
    let shoot = |k0: f64| -> ([f64; 4], f64) {
        let mut min_k = f64::INFINITY;
        let (y, _) = integrate_dop853(rhs, 0.0, 1.0, [0.0, k0, 0.0, 0.0], ODE_TOL, atol, |_, y| {
            min_k = min_k.min(y[1])
        })
        .unwrap_or_else(|e| panic!("planar elastica: integration failed: {e:?}"));
        (y, min_k)
    };
    // κ0 = 0 gives θ' < 0 at once; beyond the separatrix value
    // sqrt(2λ(1 + ε/2)) the first integral keeps θ' > 0 for ever.
    let k_hi = 1.01 * (2.0 * lam * (1.0 + 0.5 * eps)).sqrt();
    let k0 = brent(|k| shoot(k).1, 0.0, k_hi, 0.0)
        .expect("planar elastica (root shooting): no root bracketed");
    let (y, _) = shoot(k0);
    (l * y[2], sign * l * y[3], sign * y[0])
}

// ---------------------------------------------------------------------------
// Elliptic integrals (Carlson's symmetric forms; AGM for the complete ones)
// ---------------------------------------------------------------------------

/// Carlson's symmetric elliptic integral of the first kind
/// R_F(x, y, z) = ½∫₀^∞ dt / sqrt((t+x)(t+y)(t+z)), for x, y, z ≥ 0 with
/// at most one zero. Duplication algorithm (Carlson 1995), relative error
/// below 1e-16 before round-off.
pub fn carlson_rf(x: f64, y: f64, z: f64) -> f64 {
    assert!(
        x >= 0.0 && y >= 0.0 && z >= 0.0,
        "carlson_rf: negative argument"
    );
    let (mut x, mut y, mut z) = (x, y, z);
    let a0 = (x + y + z) / 3.0;
    // Iterate until the deviations are small enough that the 5th-order
    // Taylor expansion in them is exact to double precision.
    let q =
        (3.0 * 1e-17_f64).powf(-1.0 / 6.0) * (a0 - x).abs().max((a0 - y).abs()).max((a0 - z).abs());
    let mut a = a0;
    let mut pow4 = 1.0;
    let (x0, y0) = (x, y);
    while pow4 * q >= a.abs() {
        let (sx, sy, sz) = (x.sqrt(), y.sqrt(), z.sqrt());
        let lam = sx * sy + sy * sz + sz * sx;
        a = 0.25 * (a + lam);
        x = 0.25 * (x + lam);
        y = 0.25 * (y + lam);
        z = 0.25 * (z + lam);
        pow4 *= 0.25;
    }
    let xx = (a0 - x0) * pow4 / a;
    let yy = (a0 - y0) * pow4 / a;
    let zz = -xx - yy;
    let e2 = xx * yy - zz * zz;
    let e3 = xx * yy * zz;
    (1.0 - e2 / 10.0 + e3 / 14.0 + e2 * e2 / 24.0 - 3.0 * e2 * e3 / 44.0) / a.sqrt()
}

/// Carlson's symmetric elliptic integral of the second kind
/// R_D(x, y, z) = (3/2)∫₀^∞ dt / ((t+z) sqrt((t+x)(t+y)(t+z))), for
/// x, y ≥ 0 (not both zero) and z > 0. Duplication algorithm.
pub fn carlson_rd(x: f64, y: f64, z: f64) -> f64 {
    assert!(x >= 0.0 && y >= 0.0 && z > 0.0, "carlson_rd: bad argument");
    let (mut x, mut y, mut z) = (x, y, z);
    let a0 = (x + y + 3.0 * z) / 5.0;
    let q = (0.25 * 1e-17_f64).powf(-1.0 / 6.0)
        * (a0 - x).abs().max((a0 - y).abs()).max((a0 - z).abs());
    let mut a = a0;
    let mut pow4 = 1.0;
    let mut sum = 0.0;
    let (x0, y0) = (x, y);
    while pow4 * q >= a.abs() {
        let (sx, sy, sz) = (x.sqrt(), y.sqrt(), z.sqrt());
        let lam = sx * sy + sy * sz + sz * sx;
        sum += pow4 / (sz * (z + lam));
        a = 0.25 * (a + lam);
        x = 0.25 * (x + lam);
        y = 0.25 * (y + lam);
        z = 0.25 * (z + lam);
        pow4 *= 0.25;
    }
    let xx = (a0 - x0) * pow4 / a;
    let yy = (a0 - y0) * pow4 / a;
    let zz = -(xx + yy) / 3.0;
    let xy = xx * yy;
    let z2 = zz * zz;
    let e2 = xy - 6.0 * z2;
    let e3 = (3.0 * xy - 8.0 * z2) * zz;
    let e4 = 3.0 * (xy - z2) * z2;
    let e5 = xy * z2 * zz;
    let series = 1.0 - 3.0 * e2 / 14.0 + e3 / 6.0 + 9.0 * e2 * e2 / 88.0
        - 3.0 * e4 / 22.0
        - 9.0 * e2 * e3 / 52.0
        + 3.0 * e5 / 26.0;
    pow4 * series / (a * a.sqrt()) + 3.0 * sum
}

/// (F(φ, k), E(φ, k)) from sin φ, cos φ, k² and k'² = 1 − k², which the
/// callers pass separately so that nothing cancels when cos φ or k' is
/// tiny: F = s R_F(c², Δ², 1), E = F − (k²/3) s³ R_D(c², Δ², 1) with
/// Δ² = 1 − k² s² = c² + k'² s².
fn legendre_fe(sin_phi: f64, cos_phi: f64, k2: f64, kp2: f64) -> (f64, f64) {
    let (s, c) = (sin_phi, cos_phi);
    let delta2 = c * c + kp2 * s * s;
    let f = s * carlson_rf(c * c, delta2, 1.0);
    (f, f - k2 * s * s * s * carlson_rd(c * c, delta2, 1.0) / 3.0)
}

/// Incomplete elliptic integral of the first kind
/// F(φ, k) = ∫₀^φ dψ / sqrt(1 − k² sin²ψ), for |φ| ≤ π/2 and 0 ≤ k ≤ 1
/// (k = 1 requires |φ| < π/2).
pub fn elliptic_f(phi: f64, k: f64) -> f64 {
    let (s, c) = phi.sin_cos();
    legendre_fe(s, c, k * k, (1.0 - k) * (1.0 + k)).0
}

/// Incomplete elliptic integral of the second kind
/// E(φ, k) = ∫₀^φ sqrt(1 − k² sin²ψ) dψ, for |φ| ≤ π/2 and 0 ≤ k ≤ 1.
pub fn elliptic_e(phi: f64, k: f64) -> f64 {
    let (s, c) = phi.sin_cos();
    legendre_fe(s, c, k * k, (1.0 - k) * (1.0 + k)).1
}

/// Complete elliptic integral of the first kind K(k), 0 ≤ k < 1, by the
/// arithmetic–geometric mean (independent of the Carlson routines).
pub fn complete_elliptic_k(k: f64) -> f64 {
    complete_elliptic_ke(k).0
}

/// Complete elliptic integral of the second kind E(k), 0 ≤ k ≤ 1, by the
/// arithmetic–geometric mean.
pub fn complete_elliptic_e(k: f64) -> f64 {
    if k == 1.0 {
        return 1.0;
    }
    complete_elliptic_ke(k).1
}

/// (K(k), E(k)) by the AGM: K = π / (2 AGM(1, k')),
/// E = K (1 − Σ 2^(n−1) c_n²) with c₀ = k, c_{n+1} = (a_n − b_n)/2.
fn complete_elliptic_ke(k: f64) -> (f64, f64) {
    assert!((0.0..1.0).contains(&k), "complete elliptic: need 0 ≤ k < 1");
    let mut a = 1.0;
    let mut b = ((1.0 - k) * (1.0 + k)).sqrt();
    let mut pow2 = 0.5;
    let mut sum = pow2 * k * k;
    for _ in 0..64 {
        let c = 0.5 * (a - b);
        // Stop once c_n is at round-off level: the next term would be
        // O(ε²)·2ⁿ, whereas continuing would keep adding 2ⁿ·(rounding noise)².
        if c.abs() <= f64::EPSILON * a {
            break;
        }
        let an = 0.5 * (a + b);
        b = (a * b).sqrt();
        a = an;
        pow2 *= 2.0;
        sum += pow2 * c * c;
    }
    let kk = PI / (2.0 * a);
    (kk, kk * (1.0 - sum))
}

// ---------------------------------------------------------------------------
// 1b. Inextensible planar elastica in closed form (second oracle)
// ---------------------------------------------------------------------------

/// Closed-form inextensible planar elastica under a transverse dead tip
/// force (Bisshopp & Drucker 1945): same problem and return convention as
/// [`planar_elastica_tip_load`] with `ea = ∞`.
///
/// With α the tip angle, k = sqrt((1 + sin α)/2) and ψ₁ = asin(1/(k√2)),
/// `PL²/EI = [K(k) − F(ψ₁, k)]²`, `x_tip = sqrt(2 sin α · EI/P)` and
/// `y_tip·sqrt(P/EI) = [K − F(ψ₁)] − 2[E(k) − E(ψ₁, k)]`.
/// The differences K − F(ψ₁) and E − E(ψ₁) are evaluated without
/// cancellation through the addition theorem: they equal F(χ, k) and
/// E(χ, k) − sqrt(sin α / 2) with sin χ = sqrt(sin α)/k, cos χ = k'/k.
/// The unknown is parametrised by δ = π/2 − α, for which k = cos(δ/2) and
/// k' = sin(δ/2) exactly, so large loads (α → π/2) lose no precision.
///
/// Accuracy: `v` and `phi` about 1e-14 relative for PL²/EI ≥ 1e-2. The
/// shortening u = L − x_tip is formed by difference, so its relative error
/// is about 1e-16/(u/L) (1e-11 at PL²/EI = 0.02); use the ODE oracle for
/// tiny loads.
pub fn planar_elastica_elliptic(l: f64, ei: f64, p: f64) -> (f64, f64, f64) {
    assert!(
        l > 0.0 && ei > 0.0 && p.is_finite(),
        "elliptic elastica: bad input"
    );
    if p == 0.0 {
        return (0.0, 0.0, 0.0);
    }
    let sign = p.signum();
    let lam = p.abs() * l * l / ei;
    let sqrt_lam = lam.sqrt();
    // (F(χ, k), E(χ, k), sin α) for a given δ, with sin χ, cos χ, k² and
    // k'² formed directly from δ: cos χ = tan(δ/2) and k' = sin(δ/2) are
    // tiny for large loads and must not be recovered from χ or k.
    let integrals = |delta: f64| {
        let (kp, k) = (0.5 * delta).sin_cos();
        let sin_alpha = delta.cos();
        let (f, e) = legendre_fe(sin_alpha.sqrt() / k, kp / k, k * k, kp * kp);
        (f, e, sin_alpha)
    };
    // G(δ) = F(χ(δ), k(δ)) − sqrt(λ): +∞ as δ → 0 (K diverges like
    // ln(8/δ)), −sqrt(λ) at δ = π/2; decreasing in between.
    let g = |delta: f64| integrals(delta).0 - sqrt_lam;
    let mut d_lo = 0.5;
    while g(d_lo) <= 0.0 {
        d_lo *= 0.5;
        assert!(d_lo > 1e-300, "elliptic elastica: load too large");
    }
    let delta = brent(g, d_lo, FRAC_PI_2, 0.0).expect("elliptic elastica: no root");
    let (ff, ee, sin_alpha) = integrals(delta);
    let x_tip = (2.0 * sin_alpha).sqrt() / ff;
    let y_tip = 1.0 - 2.0 * (ee - (0.5 * sin_alpha).sqrt()) / ff;
    (
        l * (1.0 - x_tip),
        sign * l * y_tip,
        sign * (FRAC_PI_2 - delta),
    )
}

// ---------------------------------------------------------------------------
// 2. Pure end moment: exact circular roll-up
// ---------------------------------------------------------------------------

/// `1 − sin(x)/x`, accurate for all x (series for |x| < 1).
fn one_minus_sinc(x: f64) -> f64 {
    if x.abs() < 1.0 {
        // Alternating series Σ_{n≥1} (−1)^{n+1} x^{2n}/(2n+1)!.
        let x2 = x * x;
        let mut term = x2 / 6.0;
        let mut sum: f64 = 0.0;
        let mut n = 1.0;
        while term.abs() > 1e-18 * sum.abs().max(f64::MIN_POSITIVE) {
            sum += term;
            n += 1.0;
            term *= -x2 / ((2.0 * n) * (2.0 * n + 1.0));
        }
        sum
    } else {
        1.0 - x.sin() / x
    }
}

/// `sin(x)/x`, with the limit 1 at 0.
fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-4 {
        1.0 - x * x / 6.0 * (1.0 - x * x / 20.0)
    } else {
        x.sin() / x
    }
}

/// `(1 − cos x)/x`, with the limit 0 at 0 (written as 2 sin²(x/2)/x, which
/// has no cancellation).
fn versine_over_x(x: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        2.0 * (0.5 * x).sin().powi(2) / x
    }
}

/// Exact roll-up of a cantilever (clamped at the origin along +x) by a dead
/// end moment `m` [N·m] about +z (bending toward +y for `m > 0`).
///
/// With φ = ML/EI and ρ = EI/M the rod is a circular arc and the tip is at
/// `(ρ sin φ, ρ (1 − cos φ))`, valid for any φ (several turns included;
/// axial strain is zero because the axial force is zero).
///
/// Returns `(u, v, phi)` with the same convention as
/// [`planar_elastica_tip_load`]: `u = L − x_tip` [m] (shortening), `v =
/// y_tip` [m], `phi = ML/EI` [rad] (unwrapped, not reduced modulo 2π). The
/// M → 0 limit is evaluated by series, so `m = 0` gives `(0, 0, 0)` and
/// tiny moments keep full relative precision. Accuracy: a few ulps.
pub fn end_moment_circle(l: f64, ei: f64, m: f64) -> (f64, f64, f64) {
    assert!(
        l > 0.0 && ei > 0.0 && m.is_finite(),
        "end moment: bad input"
    );
    let phi = m * l / ei;
    (l * one_minus_sinc(phi), l * versine_over_x(phi), phi)
}

// ---------------------------------------------------------------------------
// 3. General 3-D cantilever under dead tip force and moment
// ---------------------------------------------------------------------------

/// Tip state of a 3-D cantilever.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RodTip {
    /// Tip position r(L) [m] in the global frame (the root is at the
    /// origin).
    pub position: [f64; 3],
    /// Tip material frame R(L), row-major `rotation[row][col]`; column j is
    /// the tip's local axis j expressed in global coordinates (so
    /// `rotation · e1` is the tip tangent). R(0) = I.
    pub rotation: [[f64; 3]; 3],
    /// Internal moment at the root m(0) [N·m], global frame: the moment the
    /// rod exerts on the clamp about the origin, = M + r(L) × F. The clamp's
    /// reaction moment on the rod is its negative.
    pub moment_root: [f64; 3],
}

/// Non-dimensional rod data: lengths in units of L, moments in B/L and
/// forces in B/L², with B = max(EIy, EIz).
#[derive(Clone, Copy, Debug)]
struct RodScaled {
    /// 1/(EA L²/B) (0 when inextensible).
    inv_ea: f64,
    /// (B/GJ, B/EIy, B/EIz).
    inv_c: [f64; 3],
    /// Scaled tip force.
    f: [f64; 3],
    /// Scaled tip moment.
    m: [f64; 3],
    /// Moment scale B/L [N·m] for converting back.
    moment_unit: f64,
}

fn rod_scaled(l: f64, ea: f64, gj: f64, eiy: f64, eiz: f64, f: [f64; 3], m: [f64; 3]) -> RodScaled {
    assert!(l > 0.0 && l.is_finite(), "rod: bad length {l}");
    assert!(ea > 0.0, "rod: bad EA {ea}");
    for (name, v) in [("GJ", gj), ("EIy", eiy), ("EIz", eiz)] {
        assert!(v > 0.0 && v.is_finite(), "rod: bad {name} {v}");
    }
    assert!(
        f.iter().chain(m.iter()).all(|v| v.is_finite()),
        "rod: non-finite load"
    );
    let b = eiy.max(eiz);
    RodScaled {
        inv_ea: b / (ea * l * l),
        inv_c: [b / gj, b / eiy, b / eiz],
        f: scale3(f, l * l / b),
        m: scale3(m, l / b),
        moment_unit: b / l,
    }
}

/// Derivatives of position and (unnormalised) quaternion for internal
/// moment `m` and force `f` (both scaled, global frame).
fn rod_kinematics(q: &[f64], m: [f64; 3], f: [f64; 3], p: &RodScaled) -> ([f64; 3], [f64; 4]) {
    let r = quat_to_matrix(q);
    // Body-frame moment μ = Rᵀ m and curvature κ = C⁻¹ μ.
    let mu = [
        r[0][0] * m[0] + r[1][0] * m[1] + r[2][0] * m[2],
        r[0][1] * m[0] + r[1][1] * m[1] + r[2][1] * m[2],
        r[0][2] * m[0] + r[1][2] * m[1] + r[2][2] * m[2],
    ];
    let kappa = [mu[0] * p.inv_c[0], mu[1] * p.inv_c[1], mu[2] * p.inv_c[2]];
    let t = [r[0][0], r[1][0], r[2][0]];
    let stretch = 1.0 + dot3(t, f) * p.inv_ea;
    // q' = ½ q ⊗ (0, κ) is R' = R hat(κ) (κ is a body-frame rate).
    let (w, v) = (q[0], [q[1], q[2], q[3]]);
    let vxk = cross3(v, kappa);
    let dq = [
        -0.5 * dot3(v, kappa),
        0.5 * (w * kappa[0] + vxk[0]),
        0.5 * (w * kappa[1] + vxk[1]),
        0.5 * (w * kappa[2] + vxk[2]),
    ];
    (scale3(t, stretch), dq)
}

/// Integrates the full rod state y = (r, q, m) from the root with root
/// moment `m0` (scaled) under scaled force `f`.
fn rod_integrate_full(
    p: &RodScaled,
    f: [f64; 3],
    m0: [f64; 3],
) -> Result<[f64; 10], IntegrationError> {
    let rhs = |_s: f64, y: &[f64; 10]| -> [f64; 10] {
        let m = [y[7], y[8], y[9]];
        let (dr, dq) = rod_kinematics(&y[3..7], m, f, p);
        // Moment balance m' + r' × n = 0 with n ≡ f.
        let dm = cross3(f, dr);
        [
            dr[0], dr[1], dr[2], dq[0], dq[1], dq[2], dq[3], dm[0], dm[1], dm[2],
        ]
    };
    let y0 = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, m0[0], m0[1], m0[2]];
    integrate_dop853(rhs, 0.0, 1.0, y0, ODE_TOL, [ODE_TOL; 10], |_, _| {}).map(|(y, _)| y)
}

/// Solves the 3×3 system `a x = b` by Gaussian elimination with partial
/// pivoting; `None` if singular.
fn solve3(mut a: [[f64; 3]; 3], mut b: [f64; 3]) -> Option<[f64; 3]> {
    for col in 0..3 {
        let piv = (col..3)
            .max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
            .unwrap_or(col);
        if a[piv][col] == 0.0 || !a[piv][col].is_finite() {
            return None;
        }
        a.swap(col, piv);
        b.swap(col, piv);
        for row in col + 1..3 {
            let factor = a[row][col] / a[col][col];
            let pivot_row = a[col];
            for (ark, ack) in a[row].iter_mut().zip(pivot_row).skip(col) {
                *ark -= factor * ack;
            }
            b[row] -= factor * b[col];
        }
    }
    let mut x = [0.0; 3];
    for row in (0..3).rev() {
        let mut acc = b[row];
        for k in row + 1..3 {
            acc -= a[row][k] * x[k];
        }
        x[row] = acc / a[row][row];
    }
    Some(x)
}

/// Newton iteration on the root moment for the load fraction `lam`,
/// starting from `guess`. Returns the converged root moment and the tip
/// state.
fn rod_newton(p: &RodScaled, lam: f64, guess: [f64; 3]) -> Option<([f64; 3], [f64; 10])> {
    let f = scale3(p.f, lam);
    let m_tip = scale3(p.m, lam);
    let scale = 1.0 + max_abs3(m_tip) + max_abs3(f);
    let residual = |m0: [f64; 3]| -> Option<([f64; 3], [f64; 10])> {
        let y = rod_integrate_full(p, f, m0).ok()?;
        Some((sub3([y[7], y[8], y[9]], m_tip), y))
    };
    let mut m0 = guess;
    let (mut res, mut y) = residual(m0)?;
    // The shooting map is only as smooth as the integration error (~1e-14
    // of the scale), so stop on a tiny residual, a tiny step, or when the
    // residual stops decreasing at the noise floor.
    let res_tol = 1e-13 * scale;
    let noise_floor = 1e-11 * scale;
    for _ in 0..15 {
        let nr = max_abs3(res);
        if nr <= res_tol {
            return Some((m0, y));
        }
        // Forward-difference Jacobian ∂(m(L))/∂(m(0)).
        let h = 1e-7 * scale;
        let mut jac = [[0.0; 3]; 3];
        for j in 0..3 {
            let mut mp = m0;
            mp[j] += h;
            let (rp, _) = residual(mp)?;
            for i in 0..3 {
                jac[i][j] = (rp[i] - res[i]) / h;
            }
        }
        let step = solve3(jac, scale3(res, -1.0))?;
        let m_new = add3(m0, step);
        let (res_new, y_new) = residual(m_new)?;
        let nr_new = max_abs3(res_new);
        if nr_new.is_nan() || nr_new >= nr {
            // No progress: either converged to the noise floor or the
            // iterate is outside Newton's basin (the caller then takes a
            // smaller load step).
            return (nr <= noise_floor).then_some((m0, y));
        }
        m0 = m_new;
        res = res_new;
        y = y_new;
        if max_abs3(step) <= 1e-15 * scale && nr_new <= noise_floor {
            return Some((m0, y));
        }
    }
    None
}

/// General 3-D cantilever (Kirchhoff rod, see the module docs) clamped at
/// the origin with R(0) = I, under a dead tip force `f` [N] and a dead tip
/// moment `m` [N·m], both in global coordinates.
///
/// Arguments: length `l` [m], `ea` [N] (`f64::INFINITY` = inextensible),
/// `gj`, `eiy`, `eiz` [N·m²].
///
/// Method: shooting on the root moment m(0) so that m(L) = M, integrating
/// (r, quaternion, m) from the root with DOP853 at [`ODE_TOL`]; Newton with
/// a forward-difference Jacobian, inside a load continuation (all loads
/// scaled by λ: 0 → 1, adaptive increments, a single increment when Newton
/// converges close to the linear estimate). An increment is accepted only
/// if Newton's correction to the predictor is small, so the result is the
/// equilibrium branch connected to the unloaded state, not one of the
/// other roots of the shooting map (looped shapes) that exist at large
/// loads.
///
/// Accuracy: about 1e-13 (relative to L for positions, absolute for the
/// rotation matrix) for load parameters |F|L²/EI up to about 80, checked
/// against the planar elastica. The root-to-tip shooting amplifies
/// round-off roughly like exp(sqrt(|F|L²/EI)), so much larger loads lose
/// digits or stall.
///
/// # Panics
/// On invalid input, or if the continuation cannot reach the full load
/// (past a limit point or bifurcation of the branch, or at extreme loads).
/// Beyond buckling of a perfectly straight, axially compressed rod the
/// branch followed is the (unstable) straight one.
pub fn rod_3d_tip_loads(
    l: f64,
    ea: f64,
    gj: f64,
    eiy: f64,
    eiz: f64,
    f: [f64; 3],
    m: [f64; 3],
) -> RodTip {
    let p = rod_scaled(l, ea, gj, eiy, eiz, f, m);
    // Linear estimate of the root moment: M + L e1 × F.
    let linear_guess = |lam: f64| scale3(add3(p.m, cross3([1.0, 0.0, 0.0], p.f)), lam);
    let mut lam_done = 0.0;
    let mut m0_done = [0.0; 3];
    let mut previous: Option<(f64, [f64; 3])> = None;
    let mut tip: Option<[f64; 10]> = None;
    let mut dlam: f64 = 1.0;
    while lam_done < 1.0 {
        let lam = (lam_done + dlam).min(1.0);
        // Secant predictor along the branch once two points are known.
        let guess = match previous {
            Some((lp, mp)) => add3(
                m0_done,
                scale3(sub3(m0_done, mp), (lam - lam_done) / (lam_done - lp)),
            ),
            None => linear_guess(lam),
        };
        // Accept a step only if Newton converged close to the predictor:
        // a large correction means the iterate may have jumped to another
        // equilibrium branch (the shooting map has many roots at large
        // loads), so retry with a smaller load increment instead.
        let load_scale = 1.0 + lam * (max_abs3(p.m) + max_abs3(p.f));
        let branch_tol = 0.25 * max_abs3(sub3(guess, m0_done)) + 1e-3 * load_scale;
        let accepted =
            rod_newton(&p, lam, guess).filter(|(m0, _)| max_abs3(sub3(*m0, guess)) <= branch_tol);
        match accepted {
            Some((m0, y)) => {
                previous = Some((lam_done, m0_done));
                lam_done = lam;
                m0_done = m0;
                tip = Some(y);
                dlam = (2.0 * dlam).min(1.0);
            }
            None => {
                dlam *= 0.5;
                assert!(
                    dlam > 1e-6,
                    "rod_3d_tip_loads: continuation stalled at load fraction {lam_done}"
                );
            }
        }
    }
    let y = tip.unwrap_or([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    RodTip {
        position: [y[0] * l, y[1] * l, y[2] * l],
        rotation: quat_to_matrix(&y[3..7]),
        moment_root: scale3(m0_done, p.moment_unit),
    }
}

/// 3-D cantilever under a dead tip moment `m` [N·m] only (no force), as a
/// direct initial-value problem: the internal moment is then m(s) ≡ M, so
/// no shooting is needed. Axial stiffness is irrelevant (zero axial force).
///
/// Same frame conventions as [`rod_3d_tip_loads`]; `moment_root = m`.
/// Accuracy: position about 1e-13 L, rotation about 1e-13 times the total
/// rotation angle (checked against the closed-form helix).
pub fn rod_3d_pure_moment(l: f64, gj: f64, eiy: f64, eiz: f64, m: [f64; 3]) -> RodTip {
    let p = rod_scaled(l, f64::INFINITY, gj, eiy, eiz, [0.0; 3], m);
    let rhs = |_s: f64, y: &[f64; 7]| -> [f64; 7] {
        let (dr, dq) = rod_kinematics(&y[3..7], p.m, [0.0; 3], &p);
        [dr[0], dr[1], dr[2], dq[0], dq[1], dq[2], dq[3]]
    };
    let y0 = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0];
    let (y, _) = integrate_dop853(rhs, 0.0, 1.0, y0, ODE_TOL, [ODE_TOL; 7], |_, _| {})
        .unwrap_or_else(|e| panic!("rod_3d_pure_moment: integration failed: {e:?}"));
    RodTip {
        position: [y[0] * l, y[1] * l, y[2] * l],
        rotation: quat_to_matrix(&y[3..7]),
        moment_root: m,
    }
}

/// Exact closed-form solution of a rod with an isotropic section
/// (EIy = EIz = `ei`) under a dead tip moment `m` only: a helix.
///
/// With t = R e1 the tangent, t' = (m × t)/EI, so the tangent precesses
/// uniformly about m̂ at the rate |m|/EI; the frame is
/// R(s) = Rot(m̂, |m| s/EI) · Rot(e1, (m·e1) s (1/GJ − 1/EI)).
/// Includes the circle (m ⊥ e1) and pure torsion (m ∥ e1) as special
/// cases. Same conventions as [`rod_3d_tip_loads`]; accuracy a few ulps.
pub fn rod_3d_isotropic_pure_moment_exact(l: f64, gj: f64, ei: f64, m: [f64; 3]) -> RodTip {
    assert!(l > 0.0 && gj > 0.0 && ei > 0.0, "helix: bad input");
    let mn = norm3(m);
    let e1 = [1.0, 0.0, 0.0];
    if mn == 0.0 {
        return RodTip {
            position: [l, 0.0, 0.0],
            rotation: rotation_about(e1, 0.0),
            moment_root: m,
        };
    }
    let axis = scale3(m, 1.0 / mn);
    let omega = mn * l / ei; // total precession angle
    let a = dot3(e1, axis);
    let e_perp = sub3(e1, scale3(axis, a));
    let b_perp = cross3(axis, e_perp);
    // r(L) = a m̂ L + e⊥ sin(ω)/ω·L + (m̂ × e⊥)(1 − cos ω)/ω·L.
    let position = add3(
        add3(scale3(axis, a * l), scale3(e_perp, l * sinc(omega))),
        scale3(b_perp, l * versine_over_x(omega)),
    );
    let twist = m[0] * l * (1.0 / gj - 1.0 / ei);
    let rotation = mat3_mul(&rotation_about(axis, omega), &rotation_about(e1, twist));
    RodTip {
        position,
        rotation,
        moment_root: m,
    }
}

// ---------------------------------------------------------------------------
// 4. Linear (small-deflection) limits
// ---------------------------------------------------------------------------

/// Linear cantilever under a transverse tip force `p` [N]: returns the tip
/// deflection `PL³/(3EI)` [m] and the tip rotation `PL²/(2EI)` [rad].
pub fn linear_cantilever_tip(l: f64, ei: f64, p: f64) -> (f64, f64) {
    (p * l.powi(3) / (3.0 * ei), p * l * l / (2.0 * ei))
}

/// Linear cantilever under a tip moment `m` [N·m]: returns the tip
/// deflection `ML²/(2EI)` [m] and the tip rotation `ML/EI` [rad].
pub fn linear_cantilever_tip_moment(l: f64, ei: f64, m: f64) -> (f64, f64) {
    (m * l * l / (2.0 * ei), m * l / ei)
}

/// Linear axial elongation `FL/EA` [m] under an axial force `f` [N].
pub fn linear_axial_extension(l: f64, ea: f64, f: f64) -> f64 {
    f * l / ea
}

/// Linear twist `ML/GJ` [rad] under a torque `m` [N·m].
pub fn linear_torsion_twist(l: f64, gj: f64, m: f64) -> f64 {
    m * l / gj
}

/// Leading-order tip shortening `L − x_tip` [m] of a cantilever under a
/// transverse tip force `p`: `L λ²/15 − (P/EA) λ L/3` with λ = PL²/EI
/// (bending shortening ½∫θ² ds of the linear deflection shape minus the
/// axial stretch ∫(N/EA) ds with N ≈ Pθ). Relative error O(λ²).
pub fn second_order_tip_shortening(l: f64, ei: f64, ea: f64, p: f64) -> f64 {
    let lam = p * l * l / ei;
    l * (lam * lam / 15.0 - (p / ea) * lam / 3.0)
}

// ---------------------------------------------------------------------------
// 5. Saint-Venant torsion constant of a rectangle
// ---------------------------------------------------------------------------

/// Torsion constant J [m⁴] of a solid rectangle `width` × `thickness` [m]
/// (either order) from the exact Saint-Venant series (Timoshenko & Goodier,
/// *Theory of Elasticity*, §109), with b ≥ t the longer and shorter sides:
///
/// J = (1/3) b t³ [1 − (192/π⁵)(t/b) Σ_{n = 1, 3, 5, …} tanh(nπb/(2t))/n⁵].
///
/// The series is summed directly over the first 10 001 odd terms, smallest
/// first, and the remaining tail (where tanh = 1 to double precision since
/// πb/(2t) ≥ π/2) is added as ∫ of n⁻⁵/2, so the sum is exact to about
/// 1e-18; J is accurate to a few ulps.
pub fn rectangle_torsion_constant(width: f64, thickness: f64) -> f64 {
    assert!(
        width > 0.0 && thickness > 0.0,
        "torsion constant: dimensions must be positive"
    );
    let (b, t) = if width >= thickness {
        (width, thickness)
    } else {
        (thickness, width)
    };
    let ratio = t / b;
    let arg = FRAC_PI_2 / ratio; // πb/(2t)
    const N_MAX: u32 = 20_001;
    let mut sum = 0.0;
    let mut n = N_MAX;
    while n >= 1 {
        let nf = f64::from(n);
        sum += (nf * arg).tanh() / nf.powi(5);
        if n < 2 {
            break;
        }
        n -= 2;
    }
    // Σ_{odd n > N_MAX} n⁻⁵ ≈ ∫_{N_MAX+1}^∞ x⁻⁵ dx / 2.
    sum += 1.0 / (8.0 * f64::from(N_MAX + 1).powi(4));
    b * t.powi(3) / 3.0 * (1.0 - 192.0 / PI.powi(5) * ratio * sum)
}
