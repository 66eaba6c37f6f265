//! The generated crate's set-point map: against the full flexure model on the
//! comparison grid (the goal: within 30 nm), against the improved model's Newton
//! solution it replaces at random poses the generator never saw, and its forward
//! kinematics undoing its inverse from its fitted start.

use flexfit_fitter::compare::grid;
use flexfit_generated::{
    Model, PREPARED, Pose, SET_POINT_MAP, forward, inverse, set_point_correction,
    set_point_gradient, set_point_start,
};
use flexfit_reference::mechanism::Inverse;
use flexfit_reference::solve::SolverOptions;
use flexfit_tests::reference_geometry;

#[test]
fn within_30_nm_of_the_flexure_model_on_the_comparison_grid() {
    let g = reference_geometry();
    let map = SET_POINT_MAP.expect("the reference design has a set-point map");
    let mut inverse_analysis = Inverse::new(&g, SolverOptions::default()).unwrap();
    let (mut worst, mut inside) = (0.0f64, 0);
    for (p, _) in grid(&g) {
        let pose = Pose::from_array(p);
        inside += usize::from(map.contains(&pose));
        let r = inverse_analysis.solve(&p).unwrap().actuators;
        let q = inverse(&pose).unwrap();
        for arm in 0..6 {
            worst = worst.max((q[arm] - r[arm]).abs());
        }
    }
    println!(
        "worst set-point error against the flexure model: {:.2} nm",
        worst * 1e9
    );
    assert!(inside > 0);
    assert!(worst <= 30e-9, "{worst:e} m");
}

/// A uniform number in [−1, 1] from the xorshift generator `state` (a seed of each
/// test's own, so the tests draw poses the generator never saw).
fn uniform(state: &mut u64) -> f64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    2.0 * (*state >> 11) as f64 / (1u64 << 53) as f64 - 1.0
}

#[test]
fn within_its_error_of_the_newton_solution_and_forward_undoes_inverse() {
    // uniform random poses of the workspace box (a seed of this test's own)
    let half = reference_geometry().workspace().half_ranges();
    let map = SET_POINT_MAP.unwrap();
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let (mut worst, mut round_trip) = (0.0f64, 0.0f64);
    for _ in 0..2000 {
        let p = Pose::from_array(core::array::from_fn(|k| half[k] * uniform(&mut state)));
        let q = inverse(&p).unwrap();
        let newton = PREPARED.inverse(Model::ImprovedDh, &p).unwrap();
        for arm in 0..6 {
            worst = worst.max((q[arm] - newton[arm]).abs());
        }
        let back = forward(&q).unwrap().to_array();
        for (a, b) in back.iter().zip(p.to_array()) {
            round_trip = round_trip.max((a - b).abs());
        }
    }
    println!(
        "against the Newton solution {:.3} nm (the generator's check: {:.3} nm); FK(IK(p)) − p {:.1e}",
        worst * 1e9,
        map.max_error * 1e9,
        round_trip
    );
    // the generator's worst over its own check poses is a sampled bound: poses it
    // never saw are held to the goal it fitted for
    assert!(
        worst <= flexfit_fitter::nominal::set_point_map::SET_POINT_MAP_MAX_ERROR,
        "{worst:e} m"
    );
    assert!(round_trip <= 1e-12, "{round_trip:e}");
}

#[test]
fn the_forward_start_lands_within_half_a_percent_of_the_box() {
    // the start only saves Newton steps (the iteration certifies the pose), but the
    // step count the forward kinematics is built for (one Newton step, two chord steps)
    // needs the start within ~1e-3 of the box; hold it to 5e-3 at the box's corners and
    // at random poses the generator never saw
    let half = reference_geometry().workspace().half_ranges();
    let map = SET_POINT_MAP.unwrap();
    let mut state = 0x9c1f_3e57_a0b2_64d9u64;
    let mut worst = 0.0f64;
    for i in 0..2064 {
        let u: [f64; 6] = core::array::from_fn(|k| {
            if i < 64 {
                if (i >> k) & 1 == 1 { 1.0 } else { -1.0 }
            } else {
                uniform(&mut state)
            }
        });
        let r = inverse(&Pose::from_array(core::array::from_fn(|k| u[k] * half[k]))).unwrap();
        let q = set_point_start(&map.start.coefficients, &map.start.variables(&r));
        for (k, uk) in u.iter().enumerate() {
            worst = worst.max((q[k / 2].0[k % 2] - uk).abs());
        }
    }
    println!(
        "the forward start within {worst:.2e} of the box (the generator's check: {:.2e})",
        map.start.max_error
    );
    assert!(worst <= 5e-3, "{worst:e}");
}

/// The exponent vectors of weights `w` and weighted degree `d` in the kinematics' storage
/// order (variable 0 outermost, each power from the highest down), written out here.
fn exponents(w: [u8; 6], d: u8) -> Vec<[u8; 6]> {
    fn level(k: usize, b: u8, w: &[u8; 6], e: &mut [u8; 6], out: &mut Vec<[u8; 6]>) {
        if k == 6 {
            out.push(*e);
            return;
        }
        for p in (0..=b / w[k]).rev() {
            e[k] = p;
            level(k + 1, b - p * w[k], w, e, out);
        }
        e[k] = 0;
    }
    let mut out = Vec::new();
    level(0, d, &w, &mut [0; 6], &mut out);
    out
}

#[test]
fn the_curvature_bound_holds() {
    // the bound the forward kinematics accepts a Newton step by: recomputed from the
    // coefficients, and the Taylor remainder of the generated code against it at random
    // pairs of points up to 1 % beyond the box
    let map = SET_POINT_MAP.unwrap();
    let exps = exponents(map.weights, map.degree);
    assert_eq!(exps.len(), map.coefficients.0[0].len());
    let b = flexfit_generated::CURVATURE_BOX;
    let mut k = 0.0f64;
    for arm in 0..6 {
        let sum: f64 = exps
            .iter()
            .enumerate()
            .map(|(j, e)| {
                let n: f64 = e.iter().map(|&x| f64::from(x)).sum();
                let c = map.coefficients.0[arm / 2][j].0[arm % 2];
                c.abs() * n * (n - 1.0) * b.powf((n - 2.0).max(0.0))
            })
            .sum();
        k = k.max(0.5 * sum);
    }
    assert!(map.curvature >= k, "{} < {k}", map.curvature);
    let mut state = 0x51d3_a7e4_90c2_b86fu64;
    let mut rnd = || uniform(&mut state);
    let mut worst = 0.0f64;
    for i in 0..1000 {
        let scale = [1e-1, 1e-2, 1e-3][i % 3];
        let u: [f64; 6] = core::array::from_fn(|_| b * rnd());
        let v: [f64; 6] = core::array::from_fn(|k| (u[k] + scale * rnd()).clamp(-b, b));
        let du = (0..6).map(|k| (v[k] - u[k]).abs()).fold(0.0, f64::max);
        let d = set_point_gradient(&map.coefficients, &u);
        let c = set_point_correction(&map.coefficients, &v);
        for arm in 0..6 {
            let lane = |s: &flexfit_generated::Six<f64>| s[arm / 2].0[arm % 2];
            let mut linear = lane(&d.v);
            for k in 0..6 {
                linear += lane(&d.d[k]) * (v[k] - u[k]);
            }
            let remainder = (lane(&c) - linear).abs();
            worst = worst.max(remainder / (du * du));
            // 1e-15 m: the evaluation's round-off, which the bound does not cover
            assert!(
                remainder <= map.curvature * du * du + 1e-15,
                "{remainder:e} at {u:?} → {v:?}"
            );
        }
    }
    println!(
        "curvature bound {:.3e} m; worst remainder / ‖Δu‖² {worst:.3e} m",
        map.curvature
    );
}
