//! One full hinge sweep (81 angles over ±20°) at the solver's default accuracy.

use criterion::{Criterion, criterion_group, criterion_main};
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
}

criterion_group!(benches, bench);
criterion_main!(benches);
