//! Can the set-point map (first-order strut + polynomial in the box coordinates u ∈
//! [−1, 1]⁶) be fitted directly to the full flexure model's inverse analysis, and meet
//! 0.3 µm against it, for the soft corners of the design family? Per design (50 µm leaves
//! × J 1 and 3, 150 µm × J 0.3, the reference as the control): the reference solved at
//! the 64 box vertices and uniform random poses (fixed seed, visited along a
//! nearest-neighbour tour), 3.5 samples per coefficient of the largest candidate; the
//! correction (reference set-points − the first-order strut's) fitted by least squares
//! (faer's SVD) for the weights of `weights_for` and the weighted degrees closest to 100,
//! 200 and 400 terms; each checked on the comparison grid (`compare::grid`) and on 200
//! random poses not fitted, each also over the arm-poses whose leaves are all below
//! π²EI/L² ("straight leaves"), and for the soft designs a second fit per arm to those
//! samples alone; one degree beyond 400 terms on the same samples (~2 per coefficient).
//! For comparison, the improved model with its load correction (fitted now, its own 464
//! reference solves) on the same grid, and the grid solved a second time in reverse
//! order (how much the reference depends on its warm start). For the ~400-term fit,
//! its worst residual per band of leaf compression and its five worst samples solved
//! again from the undeformed state (on stderr).
//!
//! `RAYON_NUM_THREADS=1 cargo run --release -p flexfit-fitter --example soft_map [NAME]`
//! (about 8 minutes on one core, 2/3 of it the 50 µm / J×3 design at ~0.12 s per solve;
//! with NAME only the designs whose name starts with it, e.g. "50 µm").

use faer::Mat;
use flexfit_fitter::compare::grid;
use flexfit_fitter::nominal::set_point_map::flexure_model::tour as nearest_neighbour_tour;
use flexfit_fitter::nominal::set_point_map::weights_for;
use flexfit_fitter::nominal::{Constants, ModelKind, build};
use flexfit_kinematics::{
    Manipulator, Model, Pose, Prepared, SET_POINT_MAP_MAX_DEGREE, set_point_map_exponents,
    set_point_map_terms,
};
use flexfit_reference::geometry::Geometry;
use flexfit_reference::mechanism::Inverse;
use flexfit_reference::solve::SolverOptions;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

const REFERENCE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../geometry/reference.toml");
/// Terms per arm the candidates aim at.
const TARGETS: [usize; 3] = [100, 200, 400];
/// Samples per coefficient of the largest candidate.
const SAMPLES_PER_TERM: f64 = 3.5;
/// Random poses of the check that were not fitted.
const UNSEEN: usize = 200;
/// Wall time after which no more samples are solved, s (the ~8 minutes a design may take,
/// less the grid, the unseen poses and the load correction).
const SAMPLE_BUDGET: f64 = 300.0;

/// A solved pose: box coordinates, the reference's set-points (m) and per arm the
/// largest compression of a member relative to π²EI/L² (above 1: a leaf past buckling).
struct Solved {
    u: [f64; 6],
    r: [f64; 6],
    ratio: [f64; 6],
}

fn random(n: usize, seed: u64) -> Vec<[f64; 6]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| core::array::from_fn(|_| rng.random_range(-1.0..=1.0)))
        .collect()
}

/// `points` along a greedy nearest-neighbour tour from the neutral pose (warm starts).
fn tour(points: Vec<[f64; 6]>) -> Vec<[f64; 6]> {
    nearest_neighbour_tour(points, [0.0; 6])
}

/// The reference at the box coordinates `us` in order, until `budget` seconds have passed;
/// failures are printed and skipped. Returns the solved poses and the number of solves.
fn solve_all(
    inverse: &mut Inverse,
    half: &[f64; 6],
    us: &[[f64; 6]],
    budget: f64,
) -> (Vec<Solved>, usize) {
    let start = Instant::now();
    let (mut out, mut solves) = (Vec::with_capacity(us.len()), 0);
    for u in us {
        if start.elapsed().as_secs_f64() > budget {
            eprintln!("  sample budget spent after {solves} solves");
            break;
        }
        let p: [f64; 6] = core::array::from_fn(|k| u[k] * half[k]);
        solves += 1;
        match inverse.solve(&p) {
            Ok(r) => out.push(Solved {
                u: *u,
                r: r.actuators,
                ratio: inverse.compression_ratios(),
            }),
            Err(e) => eprintln!("  failed at u = {u:.3?}: {e}"),
        }
    }
    (out, solves)
}

/// The first-order strut's set-points at box coordinates `u`.
fn first_order(m: &Manipulator, half: &[f64; 6], u: &[f64; 6]) -> [f64; 6] {
    let pose = Pose::from_array(core::array::from_fn(|k| u[k] * half[k]));
    m.inverse(Model::FirstOrder, &pose)
        .expect("the first-order strut has a closed form")
}

/// One fitted candidate: exponents and per term the six arms' coefficients, m.
struct Candidate {
    degree: u8,
    exps: Vec<[u8; 6]>,
    coefficients: Mat<f64>,
}

impl Candidate {
    fn correction(&self, u: &[f64; 6]) -> [f64; 6] {
        let mut out = [0.0; 6];
        for (j, e) in self.exps.iter().enumerate() {
            let term: f64 = (0..6).map(|k| u[k].powi(e[k] as i32)).product();
            for (arm, o) in out.iter_mut().enumerate() {
                *o += self.coefficients[(j, arm)] * term;
            }
        }
        out
    }

    /// (worst, RMS, worst where no leaf of the arm is past buckling) |map − reference|
    /// over `poses`, m.
    fn errors(&self, m: &Manipulator, half: &[f64; 6], poses: &[Solved]) -> [f64; 3] {
        let (mut worst, mut sum, mut straight) = (0.0f64, 0.0, 0.0f64);
        for p in poses {
            let (f, c) = (first_order(m, half, &p.u), self.correction(&p.u));
            for arm in 0..6 {
                let e = (f[arm] + c[arm] - p.r[arm]).abs();
                worst = worst.max(e);
                sum += e * e;
                if p.ratio[arm] < 1.0 {
                    straight = straight.max(e);
                }
            }
        }
        [
            worst,
            (sum / (6 * poses.len().max(1)) as f64).sqrt(),
            straight,
        ]
    }
}

/// Minimum-norm least squares by the thin SVD (singular values below 1e-12 of the
/// largest dropped; the samples determine every coefficient, so none is in practice).
fn least_squares(a: &Mat<f64>, b: &Mat<f64>) -> Option<Mat<f64>> {
    let svd = a.thin_svd().ok()?;
    let s: Vec<f64> = svd.S().column_vector().iter().copied().collect();
    let max = s.iter().cloned().fold(0.0, f64::max);
    let mut utb = svd.U().transpose() * b;
    for (i, si) in s.iter().enumerate() {
        for j in 0..utb.ncols() {
            utb[(i, j)] = if *si > 1e-12 * max {
                utb[(i, j)] / si
            } else {
                0.0
            };
        }
    }
    Some(svd.V() * utb)
}

/// The candidate of `weights` and `degree` fitted to `samples`; with `straight`, each
/// arm only to its samples where none of its leaves is past buckling.
fn fit(
    m: &Manipulator,
    half: &[f64; 6],
    (weights, degree): ([u8; 6], u8),
    samples: &[Solved],
    straight: bool,
) -> Candidate {
    let mut exps = Vec::new();
    set_point_map_exponents(weights, degree, |e| exps.push(e));
    let rows = |keep: &dyn Fn(&Solved) -> bool| -> Vec<&Solved> {
        samples.iter().filter(|s| keep(s)).collect()
    };
    let system = |rows: &[&Solved], arms: &[usize]| {
        let a = Mat::from_fn(rows.len(), exps.len(), |i, j| {
            (0..6)
                .map(|k| rows[i].u[k].powi(exps[j][k] as i32))
                .product()
        });
        let b = Mat::from_fn(rows.len(), arms.len(), |i, l| {
            rows[i].r[arms[l]] - first_order(m, half, &rows[i].u)[arms[l]]
        });
        least_squares(&a, &b).expect("the SVD of the sample matrix")
    };
    let coefficients = if straight {
        let mut c = Mat::zeros(exps.len(), 6);
        for arm in 0..6 {
            let x = system(&rows(&|s| s.ratio[arm] < 1.0), &[arm]);
            for j in 0..exps.len() {
                c[(j, arm)] = x[(j, 0)];
            }
        }
        c
    } else {
        system(&rows(&|_| true), &[0, 1, 2, 3, 4, 5])
    };
    Candidate {
        degree,
        exps,
        coefficients,
    }
}

/// Where `c`'s residual on `samples` lies: its worst per band of the arm's leaf
/// compression (× π²EI/L²), and the five worst samples solved again from the undeformed
/// state (a fresh inverse analysis): does their set-point depend on the warm start?
fn diagnose(g: &Geometry, m: &Manipulator, half: &[f64; 6], c: &Candidate, samples: &[Solved]) {
    const EDGES: [f64; 4] = [0.5, 0.8, 1.0, f64::INFINITY];
    let (mut worst, mut count) = ([0.0f64; 4], [0usize; 4]);
    let mut all = Vec::new();
    for (i, s) in samples.iter().enumerate() {
        let (f, k) = (first_order(m, half, &s.u), c.correction(&s.u));
        for arm in 0..6 {
            let e = (f[arm] + k[arm] - s.r[arm]).abs();
            let band = EDGES.iter().position(|&x| s.ratio[arm] < x).unwrap_or(3);
            worst[band] = worst[band].max(e);
            count[band] += 1;
            all.push((e, i, arm));
        }
    }
    eprintln!(
        "  D{} residual by compression band <0.5 / 0.5-0.8 / 0.8-1 / >=1: worst {:.0?} nm over {count:?} arm-samples",
        c.degree,
        worst.map(|w| w * 1e9)
    );
    all.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut seen = Vec::new();
    for &(e, i, arm) in &all {
        if seen.len() == 5 {
            break;
        }
        if seen.contains(&i) {
            continue;
        }
        seen.push(i);
        let s = &samples[i];
        let p: [f64; 6] = core::array::from_fn(|k| s.u[k] * half[k]);
        let mut fresh = Inverse::new(g, SolverOptions::default()).expect("arms");
        let again = match fresh.solve(&p) {
            Ok(r) => format!("{:.1} nm", (r.actuators[arm] - s.r[arm]).abs() * 1e9),
            Err(err) => format!("fails: {err}"),
        };
        eprintln!(
            "  residual {:.0} nm at arm {}, u = {:.2?}, compression {:.2}; from the undeformed state the set-point moves by {again}",
            e * 1e9,
            arm + 1,
            s.u,
            s.ratio[arm]
        );
    }
}

fn design(name: &str, text: &str) {
    let t0 = Instant::now();
    let g = Geometry::from_str(text, name).expect("a valid design");
    let half = g.workspace().half_ranges();
    let nominal = build(
        &g,
        0,
        ModelKind::ImprovedDhLoad,
        Constants::Fit,
        None,
        false,
    )
    .expect("the improved model with its load correction");
    let m = nominal.manipulator;
    let build_time = t0.elapsed().as_secs_f64();
    let mean = m.arms.iter().map(|a| a.length()).sum::<f64>() / 6.0;
    let weights = weights_for(half, mean);
    let mut degrees: Vec<u8> = TARGETS
        .iter()
        .map(|&t| {
            (1..=SET_POINT_MAP_MAX_DEGREE)
                .min_by(|&a, &b| {
                    let d = |d| {
                        (set_point_map_terms(weights, d) as f64 / t as f64)
                            .ln()
                            .abs()
                    };
                    d(a).total_cmp(&d(b))
                })
                .unwrap_or(1)
        })
        .collect();
    degrees.dedup();
    let top = degrees.iter().copied().max().unwrap_or(1);
    let wanted = (SAMPLES_PER_TERM * set_point_map_terms(weights, top) as f64).ceil() as usize;
    // one degree more on the same samples (about 2 per coefficient): does the error
    // still fall?
    degrees.push(top + 1);

    let mut inverse = Inverse::new(&g, SolverOptions::default()).expect("arms");
    let vertices: Vec<[f64; 6]> = (0..64)
        .map(|i| core::array::from_fn(|k| if (i >> k) & 1 == 1 { 1.0 } else { -1.0 }))
        .collect();
    let mut us = vertices;
    us.extend(random(wanted.saturating_sub(64), 0x50f7_3a90));
    let t1 = Instant::now();
    let (samples, sample_solves) = solve_all(&mut inverse, &half, &tour(us), SAMPLE_BUDGET);
    let sample_time = t1.elapsed().as_secs_f64();

    let grid_u: Vec<[f64; 6]> = grid(&g)
        .iter()
        .map(|(p, _)| core::array::from_fn(|k| p[k] / half[k]))
        .collect();
    let t2 = Instant::now();
    let (on_grid, grid_solves) = solve_all(&mut inverse, &half, &grid_u, f64::INFINITY);
    let grid_time = t2.elapsed().as_secs_f64();
    let reversed: Vec<[f64; 6]> = grid_u.iter().rev().cloned().collect();
    let (again, _) = solve_all(&mut inverse, &half, &reversed, f64::INFINITY);
    let (mut path_noise, mut moved) = (0.0f64, 0);
    for (p, q) in again.iter().zip(on_grid.iter().rev()) {
        for arm in 0..6 {
            let d = (p.r[arm] - q.r[arm]).abs();
            path_noise = path_noise.max(d);
            moved += usize::from(d > 1e-9);
        }
    }
    let t3 = Instant::now();
    let (unseen, unseen_solves) = solve_all(
        &mut inverse,
        &half,
        &tour(random(UNSEEN, 0x0_5ee7)),
        f64::INFINITY,
    );
    let unseen_time = t3.elapsed().as_secs_f64();

    let prepared = Prepared::new(&m);
    let (mut improved, mut improved_sum) = (0.0f64, 0.0);
    for p in &on_grid {
        let pose = Pose::from_array(core::array::from_fn(|k| p.u[k] * half[k]));
        let q = prepared
            .inverse(Model::ImprovedDh, &pose)
            .expect("improved");
        for (qa, ra) in q.iter().zip(&p.r) {
            improved = improved.max((qa - ra).abs());
            improved_sum += (qa - ra).powi(2);
        }
    }
    let improved_rms = (improved_sum / (6 * on_grid.len().max(1)) as f64).sqrt();
    let buckled = |poses: &[Solved]| {
        let n = poses
            .iter()
            .flat_map(|p| p.ratio)
            .filter(|&x| x >= 1.0)
            .count();
        let max = poses.iter().flat_map(|p| p.ratio).fold(0.0, f64::max);
        (n, 6 * poses.len(), max)
    };
    let any_buckled = buckled(&samples).0 > 0;

    for &degree in &degrees {
        let n = set_point_map_terms(weights, degree);
        for straight in [false, true] {
            if samples.len() * 2 < n * 3 || (straight && !any_buckled) {
                continue;
            }
            let t = Instant::now();
            let c = fit(&m, &half, (weights, degree), &samples, straight);
            let fit_time = t.elapsed().as_secs_f64();
            let [fw, _, fs] = c.errors(&m, &half, &samples);
            let [gw, gr, gs] = c.errors(&m, &half, &on_grid);
            let [uw, ur, us] = c.errors(&m, &half, &unseen);
            if degree == top && !straight {
                diagnose(&g, &m, &half, &c, &samples);
            }
            let nm = |x: f64| format!("{:.1}", x * 1e9);
            println!(
                "| {name} | {weights:?} D{}{} | {n} | {} | {} | {} | {} | {} | {} | {} | {} | {:.0} | {:.2} |",
                c.degree,
                if straight {
                    ", straight leaves only"
                } else {
                    ""
                },
                samples.len(),
                nm(if straight { fs } else { fw }),
                nm(gw),
                nm(gr),
                nm(gs),
                nm(uw),
                nm(ur),
                nm(us),
                improved * 1e9,
                fit_time
            );
        }
    }
    let (bs, ns, ms) = buckled(&samples);
    let (bg, ng, mg) = buckled(&on_grid);
    eprintln!(
        "{name}: improved+load on the grid worst {:.1} nm, RMS {:.1} nm; arm-poses past \
         buckling: samples {bs}/{ns} (largest compression {ms:.2} π²EI/L²), grid {bg}/{ng} \
         ({mg:.2}); grid solved again in reverse: largest change {path_noise:.2e} m, {moved} \
         arm-poses moved by more than 1 nm; reference solves {} + 464 for the load correction \
         ({} samples solved of {sample_solves}, {}/{grid_solves} grid ×2, {}/{unseen_solves} \
         unseen); times: build with load correction {build_time:.1} s, samples \
         {sample_time:.1} s ({:.1} ms/solve), grid {grid_time:.1} s, unseen {unseen_time:.1} \
         s, total {:.1} s",
        improved * 1e9,
        improved_rms * 1e9,
        sample_solves + 2 * grid_solves + unseen_solves,
        samples.len(),
        on_grid.len(),
        unseen.len(),
        1e3 * sample_time / sample_solves.max(1) as f64,
        t0.elapsed().as_secs_f64()
    );
}

fn main() {
    let text = std::fs::read_to_string(REFERENCE).expect("geometry/reference.toml");
    let variant = |thickness: f64, factor: f64| {
        text.replace(
            "thickness = 1.0e-4 ",
            &format!("thickness = {thickness:e} "),
        )
        .replace("j = 7.2e-14 ", &format!("j = {:e} ", 7.2e-14 * factor))
    };
    println!(
        "| design | weights, degree | terms | samples | fit residual (nm) | grid worst | grid RMS | grid worst, straight leaves | unseen worst | unseen RMS | unseen worst, straight leaves | improved+load grid worst | fit time (s) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    // an argument runs only the designs whose name starts with it ("50 µm": both soft ones)
    let only = std::env::args().nth(1).unwrap_or_default();
    for (name, design_text) in [
        ("reference (100 µm, J×1)", text.clone()),
        ("150 µm, J×0.3", variant(150e-6, 0.3)),
        ("50 µm, J×1", variant(50e-6, 1.0)),
        ("50 µm, J×3", variant(50e-6, 3.0)),
    ] {
        if name.starts_with(&only) {
            design(name, &design_text);
        }
    }
}
