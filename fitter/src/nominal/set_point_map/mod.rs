//! The set-point map of the generated crate: the improved D–H model's
//! set-points over the workspace box as the first-order strut plus a
//! polynomial correction (`flexfit_kinematics::SetPointMap`), fitted to the
//! model's Newton solution and checked against it.
//!
//! Samples: the 64 box vertices and uniform random poses (fixed seed), four
//! per coefficient; least squares by the SVD. Check: 20 000 other random
//! poses, the box's face centres and the vertices; the map's worst error over
//! them is its `max_error`. The polynomial's variables are weighted: one whose
//! half-range is less than half the largest (translations measured in mean
//! strut lengths, rotations in radians) counts twice in the degree, so it
//! enters with half the powers. The cheapest candidate (fewest terms) whose
//! check meets [`SET_POINT_MAP_MAX_ERROR`] is the map; none within [`max_terms`]
//! means the generated crate solves the model.
//!
//! The map's inverse starts from a second fit ([`PoseStart`]): the pose as a
//! polynomial of the set-points, in the variables v = (the map's Jacobian at the
//! neutral pose)⁻¹ · set-points, which are the box coordinates to first order. Its
//! degree is the highest whose terms cost at most a quarter of the map's (at most 4):
//! it only saves Newton steps, so its error is reported, not required.

pub mod choice;
pub mod flexure_model;

use super::least_squares;
use super::rounding::round;
use faer::Mat;
use flexfit_kinematics::{
    CURVATURE_BOX, Manipulator, Model, P2, Pairs, Pose, PoseStart, Prepared, SetPointMap,
    set_point_map_exponents, set_point_map_terms,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The worst error the map may have against the model, m: the generated crate
/// must stay within 30 nm of the full flexure model, and the model itself is
/// within about 10 nm of it for the reference design.
pub const SET_POINT_MAP_MAX_ERROR: f64 = 1e-8;

/// The most coefficients per arm a map may have for a manipulator on the
/// specialised path (beyond that it costs as much as the Newton solution it
/// replaces: 399 terms are 5 800 instructions per inverse, Newton 12 700).
pub const SET_POINT_MAP_MAX_TERMS: usize = 500;

/// The same for the general path, whose Newton solution costs about 4.7 times the
/// specialised one's (another arm sequence, or hinges with a parasitic rotation).
pub const SET_POINT_MAP_MAX_TERMS_GENERAL: usize = 1000;

/// [`SET_POINT_MAP_MAX_TERMS`] or [`SET_POINT_MAP_MAX_TERMS_GENERAL`] for `m`.
pub fn max_terms(m: &Manipulator) -> usize {
    if m.takes_specialised_path(Model::ImprovedDh) {
        SET_POINT_MAP_MAX_TERMS
    } else {
        SET_POINT_MAP_MAX_TERMS_GENERAL
    }
}

/// Random check poses.
const CHECK_POSES: usize = 20_000;

/// A fitted map, or why there is none.
#[derive(Clone, Debug, PartialEq)]
pub struct SetPointMapFit {
    /// 1 / half-range of the box, 1/m and 1/rad.
    pub inv_half_range: [f64; 6],
    /// The variables' weights in the degree.
    pub weights: [u8; 6],
    /// The weighted degree.
    pub degree: u8,
    /// Per coefficient (storage order), the six arms' values, m, rounded to 12
    /// significant digits.
    pub coefficients: Vec<[f64; 6]>,
    /// Worst error over the check poses, m.
    pub max_error: f64,
    /// Root-mean-square error over the check poses, m.
    pub rms_error: f64,
    /// The bound on the correction's curvature over the box
    /// (`flexfit_kinematics::SetPointMap::curvature`), m, from the rounded
    /// coefficients.
    pub curvature: f64,
    /// How many check poses.
    pub checks: usize,
    /// The start of the map's inverse (see the module docs).
    pub start: StartFit,
}

/// The fitted start of the map's inverse (`flexfit_kinematics::PoseStart`).
#[derive(Clone, Debug, PartialEq)]
pub struct StartFit {
    /// v = `matrix` · set-points, 1/m, rounded to 12 significant digits.
    pub matrix: [[f64; 6]; 6],
    /// Total degree of the polynomial.
    pub degree: u8,
    /// Per coefficient (storage order, weights all 1) its value for each of the six
    /// box coordinates u, rounded to 12 significant digits.
    pub coefficients: Vec<[f64; 6]>,
    /// Worst |q(v) − u| over the check poses (box units).
    pub max_error: f64,
}

/// Highest degree of the start's polynomial.
const START_MAX_DEGREE: u8 = 4;

impl StartFit {
    /// The box coordinates q(v) the start gives for the set-points `r` (term by term).
    pub fn value(&self, r: &[f64; 6]) -> [f64; 6] {
        let v: [f64; 6] = core::array::from_fn(|k| (0..6).map(|i| self.matrix[k][i] * r[i]).sum());
        term_by_term([1; 6], self.degree, &self.coefficients, &v)
    }
}

/// One polynomial tried.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Candidate {
    /// The variables' weights in the degree.
    pub weights: [u8; 6],
    /// The weighted degree.
    pub degree: u8,
    /// Coefficients per arm.
    pub terms: usize,
    /// Worst error over the check poses, m.
    pub max_error: f64,
}

/// What [`fit`] found: the map, if a candidate met the goal, and every
/// candidate tried, cheapest first (the map's is the last).
#[derive(Clone, Debug, PartialEq)]
pub struct Search {
    /// The crate's map: the cheapest that meets [`SET_POINT_MAP_MAX_ERROR`] against the
    /// improved model, or for a map of the full flexure model
    /// ([`choice::MapSource::FlexureModel`]) the most accurate candidate, checked
    /// against the accuracy goal by [`choice::choose`].
    pub map: Option<SetPointMapFit>,
    /// The candidates tried.
    pub tried: Vec<Candidate>,
    /// Why no candidate was tried: the model has no solution somewhere in the box
    /// (a map must cover all of it), as [`SetPointMapError`] says.
    pub unreachable: Option<SetPointMapError>,
}

impl SetPointMapFit {
    /// The map as the kinematics evaluates it; `None` when `N` or `M` is not its
    /// or its start's term count.
    pub fn to_map<const N: usize, const M: usize>(&self) -> Option<SetPointMap<f64, N, M>> {
        if self.coefficients.len() != N || self.start.coefficients.len() != M {
            return None;
        }
        // pair-major: table p holds lanes 2p and 2p + 1 of every coefficient
        fn pairs<const K: usize>(c: &[[f64; 6]]) -> Pairs<f64, K> {
            Pairs(core::array::from_fn(|p| {
                core::array::from_fn(|j| P2([c[j][2 * p], c[j][2 * p + 1]]))
            }))
        }
        Some(SetPointMap {
            inv_half_range: self.inv_half_range,
            weights: self.weights,
            degree: self.degree,
            coefficients: pairs(&self.coefficients),
            max_error: self.max_error,
            curvature: self.curvature,
            start: PoseStart {
                matrix: self.start.matrix,
                degree: self.start.degree,
                coefficients: pairs(&self.start.coefficients),
                max_error: self.start.max_error,
            },
        })
    }

    /// The fit as one of the candidates tried.
    pub fn candidate(&self) -> Candidate {
        Candidate {
            weights: self.weights,
            degree: self.degree,
            terms: self.coefficients.len(),
            max_error: self.max_error,
        }
    }

    /// The six corrections at the scaled coordinates `u`, m, term by term
    /// (the kinematics evaluates the same polynomial by Horner's scheme; the
    /// two differ by round-off, ~1e-19 m).
    pub fn correction(&self, u: &[f64; 6]) -> [f64; 6] {
        term_by_term(self.weights, self.degree, &self.coefficients, u)
    }
}

/// The six lanes of the polynomial of `weights`, `degree` and `coefficients` (storage
/// order) at `x`, term by term.
fn term_by_term(weights: [u8; 6], degree: u8, coefficients: &[[f64; 6]], x: &[f64; 6]) -> [f64; 6] {
    let mut out = [0.0; 6];
    let mut j = 0;
    set_point_map_exponents(weights, degree, |e| {
        let term: f64 = (0..6).map(|k| x[k].powi(e[k] as i32)).product();
        for (o, c) in out.iter_mut().zip(&coefficients[j]) {
            *o += c * term;
        }
        j += 1;
    });
    out
}

/// Why a map could not be fitted.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SetPointMapError {
    /// The model failed at a sample pose inside the workspace.
    #[error(
        "the improved model has no solution at the workspace pose {pose:?} (m, rad): {error}; the workspace box is larger than the model can reach"
    )]
    Model {
        /// The pose.
        pose: [f64; 6],
        /// The kinematics' error.
        error: String,
    },
}

/// The weights of the module docs for the box `half_range` of a manipulator
/// whose struts are `mean_length` long.
pub fn weights_for(half_range: [f64; 6], mean_length: f64) -> [u8; 6] {
    let s: [f64; 6] = core::array::from_fn(|k| {
        if k < 3 {
            half_range[k] / mean_length
        } else {
            half_range[k]
        }
    });
    let max = s.iter().cloned().fold(0.0, f64::max);
    s.map(|v| if v < 0.5 * max { 2 } else { 1 })
}

/// The map of `m`'s improved model over the box `half_range` (x, y, z \[m\],
/// a, b, c \[rad\]).
///
/// When the model has no solution at a sample or check pose there is no map
/// (`unreachable` says where): the generated crate then solves the model, which
/// reports the error at that pose.
pub fn fit(m: &Manipulator, half_range: [f64; 6]) -> Search {
    match search(m, half_range) {
        Ok(s) => s,
        Err(e) => Search {
            map: None,
            tried: Vec::new(),
            unreachable: Some(e),
        },
    }
}

fn search(m: &Manipulator, half_range: [f64; 6]) -> Result<Search, SetPointMapError> {
    let prepared = Prepared::new(m);
    let inv_half_range = half_range.map(|h| 1.0 / h);
    let target = |u: &[f64; 6]| -> Result<([f64; 6], [f64; 6]), SetPointMapError> {
        let pose = Pose::from_array(core::array::from_fn(|k| u[k] * half_range[k]));
        let fail = |e: flexfit_kinematics::Error| SetPointMapError::Model {
            pose: pose.to_array(),
            error: e.to_string(),
        };
        let r = prepared.inverse(Model::ImprovedDh, &pose).map_err(fail)?;
        let f = m.inverse(Model::FirstOrder, &pose).map_err(fail)?;
        // the variables as the kinematics forms them
        let v = core::array::from_fn(|k| pose.to_array()[k] * inv_half_range[k]);
        Ok((v, core::array::from_fn(|i| r[i] - f[i])))
    };
    let check: Vec<_> = vertices()
        .into_iter()
        .chain(faces())
        .chain(random(CHECK_POSES, 0x5e7_9017))
        .map(|u| target(&u))
        .collect::<Result<_, _>>()?;
    let mut tried = Vec::new();
    for (weights, degree, n) in candidates(m, half_range, max_terms(m)) {
        let samples: Vec<_> = vertices()
            .into_iter()
            .chain(random(4 * n, 0xf17_0000 + n as u64))
            .map(|u| target(&u))
            .collect::<Result<_, _>>()?;
        let Some(mut fit) = fit_candidate(&samples, weights, degree, inv_half_range) else {
            continue;
        };
        check_against(&mut fit, &check);
        tried.push(fit.candidate());
        if fit.max_error <= SET_POINT_MAP_MAX_ERROR {
            let checks: Vec<[f64; 6]> = check.iter().map(|c| c.0).collect();
            fit.start = start_of(m, half_range, &fit, &checks)?;
            return Ok(Search {
                map: Some(fit),
                tried,
                unreachable: None,
            });
        }
    }
    Ok(Search {
        map: None,
        tried,
        unreachable: None,
    })
}

/// The 64 vertices of the box, in box coordinates.
pub(crate) fn vertices() -> Vec<[f64; 6]> {
    (0..64)
        .map(|i| core::array::from_fn(|k| if (i >> k) & 1 == 1 { 1.0 } else { -1.0 }))
        .collect()
}

/// The 12 centres of the box's faces, in box coordinates.
fn faces() -> Vec<[f64; 6]> {
    (0..12)
        .map(|i| core::array::from_fn(|k| if k == i / 2 { [1.0, -1.0][i % 2] } else { 0.0 }))
        .collect()
}

/// `n` uniform random points of the box (box coordinates) from `seed`.
pub(crate) fn random(n: usize, seed: u64) -> Vec<[f64; 6]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| core::array::from_fn(|_| rng.random_range(-1.0..=1.0)))
        .collect()
}

/// The polynomials a map of `m` over the box `half_range` may take, (weights, weighted
/// degree, terms per arm), cheapest first: the module's weights and all weights 1, up
/// to `cap` terms.
pub(crate) fn candidates(
    m: &Manipulator,
    half_range: [f64; 6],
    cap: usize,
) -> Vec<([u8; 6], u8, usize)> {
    let mean = m.arms.iter().map(|a| a.length()).sum::<f64>() / 6.0;
    let w = weights_for(half_range, mean);
    let mut candidates: Vec<([u8; 6], u8, usize)> = Vec::new();
    for weights in [w, [1; 6]] {
        for degree in 1..=flexfit_kinematics::SET_POINT_MAP_MAX_DEGREE {
            let n = set_point_map_terms(weights, degree);
            if n <= cap && !candidates.iter().any(|c| c.0 == weights && c.1 == degree) {
                candidates.push((weights, degree, n));
            }
        }
    }
    candidates.sort_by_key(|c| c.2);
    candidates
}

/// The polynomial of `weights` and `degree` fitted by least squares to `samples` (box
/// coordinates, the six arms' corrections in m), its coefficients rounded, with its
/// curvature bound; not yet checked and without its start. `None` when the samples do
/// not determine every coefficient.
pub(crate) fn fit_candidate(
    samples: &[([f64; 6], [f64; 6])],
    weights: [u8; 6],
    degree: u8,
    inv_half_range: [f64; 6],
) -> Option<SetPointMapFit> {
    let mut exps = Vec::new();
    set_point_map_exponents(weights, degree, |e| exps.push(e));
    let a = Mat::from_fn(samples.len(), exps.len(), |i, j| {
        (0..6)
            .map(|k| samples[i].0[k].powi(exps[j][k] as i32))
            .product()
    });
    let b = Mat::from_fn(samples.len(), 6, |i, arm| samples[i].1[arm]);
    let x = least_squares::solve(&a, &b)?;
    let coefficients: Vec<[f64; 6]> = (0..exps.len())
        .map(|j| core::array::from_fn(|arm| round(x[(j, arm)])))
        .collect();
    Some(SetPointMapFit {
        inv_half_range,
        weights,
        degree,
        curvature: curvature(&exps, &coefficients),
        coefficients,
        max_error: 0.0,
        rms_error: 0.0,
        checks: 0,
        start: StartFit {
            matrix: [[0.0; 6]; 6],
            degree: 0,
            coefficients: Vec::new(),
            max_error: 0.0,
        },
    })
}

/// Sets `fit`'s worst and RMS error and its check count from the poses `check` (box
/// coordinates, the corrections wanted, m).
pub(crate) fn check_against(fit: &mut SetPointMapFit, check: &[([f64; 6], [f64; 6])]) {
    let (mut worst, mut sum) = (0.0f64, 0.0);
    for (u, want) in check {
        let got = fit.correction(u);
        for arm in 0..6 {
            let e = (got[arm] - want[arm]).abs();
            worst = worst.max(e);
            sum += e * e;
        }
    }
    fit.max_error = worst;
    fit.rms_error = (sum / (6 * check.len().max(1)) as f64).sqrt();
    fit.checks = check.len();
}

/// The first-order struts' set-points of `m` at the box coordinates `u` of the box
/// `half_range`, m.
pub(crate) fn first_order(
    m: &Manipulator,
    half_range: [f64; 6],
    u: &[f64; 6],
) -> Result<[f64; 6], SetPointMapError> {
    let pose = Pose::from_array(core::array::from_fn(|k| u[k] * half_range[k]));
    m.inverse(Model::FirstOrder, &pose)
        .map_err(|e| SetPointMapError::Model {
            pose: pose.to_array(),
            error: e.to_string(),
        })
}

/// The start of `fit`'s inverse for the manipulator `m` over the box `half_range`,
/// checked at `checks` (box coordinates).
pub(crate) fn start_of(
    m: &Manipulator,
    half_range: [f64; 6],
    fit: &SetPointMapFit,
    checks: &[[f64; 6]],
) -> Result<StartFit, SetPointMapError> {
    let set_points = |u: &[f64; 6]| -> Result<[f64; 6], SetPointMapError> {
        let f = first_order(m, half_range, u)?;
        let c = fit.correction(u);
        Ok(core::array::from_fn(|i| f[i] + c[i]))
    };
    let samples: Vec<[f64; 6]> = vertices()
        .into_iter()
        .chain(random(1000, 0x57a7_0000))
        .collect();
    fit_start(fit.coefficients.len(), &samples, checks, set_points)
}

/// The start of the map whose set-points at box coordinates u are `set_points(u)`, for a
/// map of `terms` coefficients, fitted at `samples` and checked at `checks` (box
/// coordinates); see the module docs.
fn fit_start(
    terms: usize,
    samples: &[[f64; 6]],
    checks: &[[f64; 6]],
    set_points: impl Fn(&[f64; 6]) -> Result<[f64; 6], SetPointMapError>,
) -> Result<StartFit, SetPointMapError> {
    let degree = (1..=START_MAX_DEGREE)
        .rev()
        .find(|&d| 4 * set_point_map_terms([1; 6], d) <= terms)
        .unwrap_or(1);
    // the map's Jacobian at the neutral pose by central differences (its third
    // derivatives are O(1) in box units: the error is ~h², far below what the fit
    // of q absorbs anyway)
    let h = 1e-4;
    let mut jac = Mat::<f64>::zeros(6, 6);
    for k in 0..6 {
        let mut plus = [0.0; 6];
        plus[k] = h;
        let mut minus = [0.0; 6];
        minus[k] = -h;
        let (a, b) = (set_points(&plus)?, set_points(&minus)?);
        for i in 0..6 {
            jac[(i, k)] = (a[i] - b[i]) / (2.0 * h);
        }
    }
    let inverse = least_squares::solve(&jac, &Mat::<f64>::identity(6, 6));
    let matrix: [[f64; 6]; 6] = match inverse {
        Some(x) => core::array::from_fn(|k| core::array::from_fn(|i| round(x[(k, i)]))),
        None => [[0.0; 6]; 6],
    };
    let mut start = StartFit {
        matrix,
        degree,
        coefficients: Vec::new(),
        max_error: f64::INFINITY,
    };
    let mut exps = Vec::new();
    set_point_map_exponents([1; 6], degree, |e| exps.push(e));
    let variables = |u: &[f64; 6]| -> Result<[f64; 6], SetPointMapError> {
        let r = set_points(u)?;
        Ok(core::array::from_fn(|k| {
            (0..6).map(|i| matrix[k][i] * r[i]).sum()
        }))
    };
    let v: Vec<[f64; 6]> = samples.iter().map(variables).collect::<Result<_, _>>()?;
    let a = Mat::from_fn(samples.len(), exps.len(), |i, j| {
        (0..6).map(|k| v[i][k].powi(exps[j][k] as i32)).product()
    });
    let b = Mat::from_fn(samples.len(), 6, |i, k| samples[i][k]);
    start.coefficients = match least_squares::solve(&a, &b) {
        Some(x) => (0..exps.len())
            .map(|j| core::array::from_fn(|k| round(x[(j, k)])))
            .collect(),
        // q(v) = v, the linearisation (never seen: the samples determine q)
        None => exps
            .iter()
            .map(|e| {
                core::array::from_fn(|k| {
                    let linear = e.iter().sum::<u8>() == 1 && e[k] == 1;
                    if linear { 1.0 } else { 0.0 }
                })
            })
            .collect(),
    };
    let mut worst = 0.0f64;
    for u in checks {
        let q = start.value(&set_points(u)?);
        for k in 0..6 {
            worst = worst.max((q[k] - u[k]).abs());
        }
    }
    start.max_error = worst;
    Ok(start)
}

/// max over the arms of ½ Σ_e |c_e| |e| (|e| − 1) b^(|e| − 2), |e| = Σ_k e_k, b =
/// `CURVATURE_BOX`: for u, u′ with every coordinate within ±b the second-order remainder
/// of every arm's correction, ½ Σ_jk ∂²c/∂u_j∂u_k (ξ) Δu_j Δu_k, is at most that times
/// ‖u′ − u‖∞², since |∂²u^e/∂u_j∂u_k| ≤ e_j (e_k − δ_jk) b^(|e| − 2) there.
/// Rounded up by one part in 10⁶, more than what its sum, its 12-digit rounding in the
/// generated crate and its rounding to f32 can take off.
fn curvature(exps: &[[u8; 6]], coefficients: &[[f64; 6]]) -> f64 {
    let mut worst = 0.0f64;
    for arm in 0..6 {
        let k: f64 = exps
            .iter()
            .zip(coefficients)
            .map(|(e, c)| {
                let n: f64 = e.iter().map(|&x| f64::from(x)).sum();
                let b = CURVATURE_BOX.powf((n - 2.0).max(0.0));
                c[arm].abs() * n * (n - 1.0) * b
            })
            .sum();
        worst = worst.max(0.5 * k);
    }
    round(worst * (1.0 + 1e-6))
}
