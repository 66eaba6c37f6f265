//! Adaptive Runge–Kutta integrator: Dormand–Prince 8(5,3), "DOP853".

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
pub(super) const MAX_STEPS: usize = 200_000;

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
