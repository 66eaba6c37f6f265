//! The reference inverse analysis of the full flexure model: one pose from the previous
//! pose of a trajectory (warm start), and one corner pose from neutral.

use criterion::{Criterion, criterion_group, criterion_main};
use flexfit_reference::geometry::Geometry;
use flexfit_reference::mechanism::Inverse;
use flexfit_reference::solve::SolverOptions;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../geometry/reference.toml");
    let g = Geometry::from_path(std::path::Path::new(path)).unwrap();
    let mut group = c.benchmark_group("reference inverse");
    group.sample_size(10);
    // a trajectory step: 50 µm and 1 mrad from the previous pose, near the corner
    let mut inv = Inverse::new(&g, SolverOptions::default()).unwrap();
    let a = [2.40e-3, -2.40e-3, 4.0e-4, 44e-3, -44e-3, 9e-3];
    let b = [2.45e-3, -2.45e-3, 4.5e-4, 45e-3, -45e-3, 1e-2];
    inv.solve(&a).unwrap();
    let mut flip = false;
    group.bench_function("next pose of a trajectory", |bench| {
        bench.iter(|| {
            flip = !flip;
            black_box(inv.solve(if flip { &b } else { &a }).unwrap())
        })
    });
    group.bench_function("corner pose from neutral", |bench| {
        bench.iter(|| {
            let mut fresh = Inverse::new(&g, SolverOptions::default()).unwrap();
            black_box(
                fresh
                    .solve(&[2.5e-3, -2.5e-3, 5e-4, 45e-3, -45e-3, 1e-2])
                    .unwrap(),
            )
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
