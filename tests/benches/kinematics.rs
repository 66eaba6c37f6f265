//! Inverse kinematics of every model and the generated crate in one run, so the ratios
//! are measured under the same conditions; forward of the generated crate.

use criterion::{Criterion, criterion_group, criterion_main};
use flexfit_generated::{
    LoadCorrection, MANIPULATOR, Manipulator, Model, PREPARED, Pose, forward, inverse,
};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let pose = Pose::new(1.7e-3, -2.1e-3, 3.0e-4, 30e-3, -25e-3, 6e-3);
    // the generated constants without the load correction: what it costs
    let mut pivot_only: Manipulator = MANIPULATOR;
    for a in &mut pivot_only.arms {
        a.load_correction = LoadCorrection::NONE;
    }
    let mut g = c.benchmark_group("inverse (six arms)");
    for (name, model) in [
        ("first-order", Model::FirstOrder),
        ("basic D-H", Model::BasicDh),
        ("improved D-H", Model::ImprovedDh),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| MANIPULATOR.inverse(model, black_box(&pose)).unwrap())
        });
    }
    g.bench_function("improved D-H, pivot shifts only", |b| {
        b.iter(|| {
            pivot_only
                .inverse(Model::ImprovedDh, black_box(&pose))
                .unwrap()
        })
    });
    g.bench_function("generated", |b| {
        b.iter(|| inverse(black_box(&pose)).unwrap())
    });
    // the baseline: what the generated `inverse` evaluated before the set-point map,
    // the model's Newton solution through the same constants
    g.bench_function("generated, Newton (before the set-point map)", |b| {
        b.iter(|| {
            PREPARED
                .inverse(Model::ImprovedDh, black_box(&pose))
                .unwrap()
        })
    });
    g.finish();
    let r = inverse(&pose).unwrap();
    c.bench_function("forward generated", |b| {
        b.iter(|| forward(black_box(&r)).unwrap())
    });
    c.bench_function(
        "forward generated, Newton (before the set-point map)",
        |b| {
            b.iter(|| {
                MANIPULATOR
                    .forward(Model::ImprovedDh, black_box(&r))
                    .unwrap()
            })
        },
    );
    let r0 = pivot_only.inverse(Model::ImprovedDh, &pose).unwrap();
    c.bench_function("forward, pivot shifts only", |b| {
        b.iter(|| {
            pivot_only
                .forward(Model::ImprovedDh, black_box(&r0))
                .unwrap()
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
