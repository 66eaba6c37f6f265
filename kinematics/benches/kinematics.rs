#![allow(clippy::needless_range_loop)]
//! Inverse kinematics of every model and forward kinematics of the improved
//! D–H model, on the reference design, over a fixed set of workspace poses.

// The tests' reference design, so that the bench times the design they check.
#[path = "../tests/common/mod.rs"]
mod common;

use criterion::{Criterion, criterion_group, criterion_main};
use flexfit_kinematics::{Model, Prepared};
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
    // The generated crate's model (degree-6 fits, load correction, through
    // `Prepared`) on the reference sequence (the specialised path) and on
    // other sequences (the general path), in the same run: the reference
    // layout with hinge(y) before hinge(x) over the same poses, and the
    // hexapod with the actuator in the strut over its own workspace.
    let tfch = common::with_load_correction(&common::reference_tfch());
    let mut yx = tfch;
    for arm in &mut yx.arms {
        arm.sequence = common::BASE_YX;
        arm.hinges = [
            common::tfch_y(),
            common::tfch_x(),
            common::tfch_y(),
            common::tfch_x(),
        ];
    }
    let strut = common::with_load_correction(&common::hexapod(common::STRUT_YX));
    let hexapod_poses: Vec<_> = poses
        .iter()
        .map(|p| {
            let v = p.to_array();
            common::hexapod_pose(core::array::from_fn(|k| v[k] / common::WORKSPACE[k]))
        })
        .collect();
    for (name, m, poses) in [
        ("generated_model/reference_sequence", tfch, &poses),
        ("generated_model/y_before_x", yx, &poses),
        ("generated_model/hexapod_strut", strut, &hexapod_poses),
    ] {
        let p = Prepared::new(&m);
        let mut i = 0;
        g.bench_function(name, |b| {
            b.iter(|| {
                i = (i + 1) % poses.len();
                p.inverse(Model::ImprovedDh, black_box(&poses[i])).unwrap()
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
