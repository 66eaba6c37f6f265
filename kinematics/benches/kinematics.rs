#![allow(clippy::needless_range_loop)]
//! Inverse kinematics of every model and forward kinematics of the improved
//! D–H model, on the reference design, over a fixed set of workspace poses.

use criterion::{Criterion, criterion_group, criterion_main};
use flexfit_kinematics::{
    ArmParams, HingeShift, LoadCorrection, MAX_TERMS, Manipulator, Model, Pose,
};
use std::hint::black_box;

/// The reference design with a cross-spring-sized pivot shift.
fn reference() -> Manipulator {
    let mut x = [[0.0; MAX_TERMS]; 3];
    x[1][1] = 7.005e-6;
    x[1][2] = -2.028e-7;
    x[1][3] = 3e-5;
    x[2][1] = -3.25e-9;
    x[2][2] = -1.6e-3;
    let mut y = [[0.0; MAX_TERMS]; 3];
    for i in 0..MAX_TERMS {
        y[0][i] = -x[1][i];
        y[2][i] = x[2][i];
    }
    let hinge = |c| HingeShift {
        coefficients: c,
        degree: 3,
        range: [-0.35, 0.35],
    };
    let hinges = [hinge(x), hinge(y), hinge(x), hinge(y)];
    let azimuth: [f64; 6] = [90.0, 30.0, 210.0, 150.0, 330.0, 270.0];
    Manipulator {
        arms: core::array::from_fn(|i| {
            let (s, c) = azimuth[i].to_radians().sin_cos();
            let p = [0.025 * c, 0.025 * s, 0.0];
            let (xa, z) = if i & 1 == 0 {
                ([c, s, 0.0], [0.0, 0.0, 1.0])
            } else {
                ([0.0, 0.0, 1.0], [-s, c, 0.0])
            };
            let y = [
                z[1] * xa[2] - z[2] * xa[1],
                z[2] * xa[0] - z[0] * xa[2],
                z[0] * xa[1] - z[1] * xa[0],
            ];
            ArmParams {
                base: core::array::from_fn(|k| p[k] - 0.074 * z[k]),
                attach: p,
                frame: [xa, y, z],
                base_frame: [xa, y, z],
                lengths: [9.75e-3, 12.5e-3, 14.75e-3, 14.75e-3, 12.5e-3, 9.75e-3],
                hinges,
                load_correction: LoadCorrection::NONE,
            }
        }),
    }
}

/// 64 poses spread over the workspace (x, y ±2.5 mm, z ±0.5 mm, a, b ±45 mrad,
/// c ±10 mrad), deterministic.
fn poses() -> Vec<Pose> {
    let half = [2.5e-3, 2.5e-3, 0.5e-3, 45e-3, 45e-3, 10e-3];
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    (0..64)
        .map(|_| {
            Pose::from_array(core::array::from_fn(|k| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                half[k] * (2.0 * (state >> 11) as f64 / (1u64 << 53) as f64 - 1.0)
            }))
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let m = reference();
    let poses = poses();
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
