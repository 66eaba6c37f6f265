//! One full hinge sweep (81 angles over ±20°) at the solver's default accuracy, and one
//! automatic-degree polynomial fit of a typical sweep (161 angles over ±0.35 rad).

use criterion::{Criterion, criterion_group, criterion_main};
use flexfit_fitter::hinge::polynomial::{FitOptions, Objective, Parity, fit_auto};
use flexfit_fitter::hinge::sweep::sweep;
use flexfit_reference::geometry::{Geometry, HingeAxis};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../geometry/reference.toml");
    let g = Geometry::from_path(std::path::Path::new(path)).unwrap();
    let mut group = c.benchmark_group("hinge sweep");
    group.sample_size(20);
    group.bench_function("tfch about x, 81 angles over ±20°", |b| {
        b.iter(|| black_box(sweep(&g, "tfch", HingeAxis::X, 20f64.to_radians(), 81, None).unwrap()))
    });
    group.finish();
    // a smooth pivot-shift-like curve (the shape of a TFCH's ε_z plus odd terms)
    let theta: Vec<f64> = (0..161).map(|i| -0.35 + 0.7 * i as f64 / 160.0).collect();
    let y: Vec<f64> = theta
        .iter()
        .map(|&t| 9.5e-3 * (1.0 - t.cos()) / 4.24 + 2e-5 * (t - t.sin()) + 1e-6 * t.sin())
        .collect();
    let mut group = c.benchmark_group("polynomial fit");
    for objective in [Objective::L2, Objective::Linf] {
        let opts = FitOptions {
            objective,
            parity: Parity::Any,
            ..FitOptions::default()
        };
        group.bench_function(format!("fit_auto {objective:?}, 161 angles"), |b| {
            b.iter(|| black_box(fit_auto(&theta, &y, &opts).unwrap()))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
