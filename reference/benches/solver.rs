//! Solver benchmarks: the validation problems at the default discretisation (converged to
//! better than 1e-8 of the member length, see tests/elastica.rs and tests/spatial.rs).

// the tests use the rest of it
#[allow(dead_code)]
#[path = "../tests/common/beam.rs"]
mod beam;

use beam::{E, L};
use criterion::{Criterion, criterion_group, criterion_main};
use flexfit_reference::solve::{Solver, SolverOptions};
use flexfit_reference::structure::Structure;
use nalgebra::Vector3;
use std::hint::black_box;

/// The strip clamped at the root, its weak axis about local y, with a dead tip load.
fn cantilever(width: f64, thickness: f64) -> Structure {
    beam::cantilever(width, thickness, Vector3::z()).0
}

fn bench(c: &mut Criterion) {
    // planar elastica, PL²/EI = 10
    let structure = cantilever(0.005, 0.0001);
    let ei = E * 0.005 * 0.0001f64.powi(3) / 12.0;
    let mut actions = structure.zero_actions();
    actions.loads[0].0 = Vector3::new(0.0, 0.0, -10.0 * ei / (L * L));
    c.bench_function("cantilever PL²/EI = 10 from rest", |b| {
        b.iter(|| {
            let mut s = Solver::new(structure.clone(), SolverOptions::default()).unwrap();
            black_box(s.solve(&actions).unwrap());
        })
    });
    // 3D, anisotropic section, dead end moment on all three axes (rotations past 60°)
    let structure = cantilever(0.002, 0.001);
    let eiy = E * 0.002 * 0.001f64.powi(3) / 12.0;
    let mut actions = structure.zero_actions();
    actions.loads[0].1 = Vector3::new(0.6, -1.2, 0.9) * (eiy / L);
    c.bench_function("3D dead end moment from rest", |b| {
        b.iter(|| {
            let mut s = Solver::new(structure.clone(), SolverOptions::default()).unwrap();
            black_box(s.solve(&actions).unwrap());
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
