#![allow(clippy::needless_range_loop)]
//! Inverse kinematics of every model and forward kinematics of the improved
//! D–H model, on the reference design, over a fixed set of workspace poses.

// The tests' reference design, so that the bench times the design they check.
#[path = "../tests/common/mod.rs"]
mod common;

use criterion::{Criterion, criterion_group, criterion_main};
use flexfit_kinematics::Model;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let m = common::reference();
    let poses = common::bench_poses();
    let mut g = c.benchmark_group("inverse");
    for (name, model) in [
        ("first_order", Model::FirstOrder),
        ("basic_dh", Model::BasicDh),
        ("improved_dh", Model::ImprovedDh),
    ] {
        let mut i = 0;
        g.bench_function(name, |b| {
            b.iter(|| {
                i = (i + 1) % poses.len();
                m.inverse(model, black_box(&poses[i])).unwrap()
            })
        });
    }
    g.finish();
    let setpoints: Vec<_> = poses
        .iter()
        .map(|p| m.inverse(Model::ImprovedDh, p).unwrap())
        .collect();
    let mut i = 0;
    c.bench_function("forward/improved_dh", |b| {
        b.iter(|| {
            i = (i + 1) % setpoints.len();
            m.forward(Model::ImprovedDh, black_box(&setpoints[i]))
                .unwrap()
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
