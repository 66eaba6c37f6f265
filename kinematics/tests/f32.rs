#![allow(clippy::needless_range_loop)]
//! The f32 build: same algorithms in single precision, compared with f64.

mod common;

use common::*;
use flexfit_kinematics::{Model, Pose};

#[test]
fn f32_build_tracks_f64() {
    let m = reference();
    let m32 = manipulator_f32(&m);
    let mut rng = Rng::new(17);
    for model in [Model::FirstOrder, Model::BasicDh, Model::ImprovedDh] {
        let (mut worst_r, mut worst_t, mut worst_a, mut max_it) = (0.0f64, 0.0f64, 0.0f64, 0u8);
        for p in corners_then_random(5064, &mut rng) {
            let p32 = Pose::from_array(p.to_array().map(|v| v as f32));
            let a64 = m.inverse(model, &p).unwrap();
            let s32 = m32.inverse_with_stats(model, &p32).unwrap();
            max_it = max_it.max(*s32.iterations.iter().max().unwrap());
            for (x, y) in a64.iter().zip(s32.actuators) {
                worst_r = worst_r.max((x - y as f64).abs());
            }
            let q32 = m32.forward(model, &s32.actuators).unwrap().to_array();
            for (k, (x, y)) in p32.to_array().iter().zip(q32).enumerate() {
                let e = (*x as f64 - y as f64).abs();
                if k < 3 {
                    worst_t = worst_t.max(e)
                } else {
                    worst_a = worst_a.max(e)
                }
            }
        }
        println!(
            "f32 {model:?}: |r32 − r64| ≤ {worst_r:.2e} m; FK(IK(p)) in f32 within {worst_t:.2e} m, \
             {worst_a:.2e} rad; ≤ {max_it} Newton iterations"
        );
        assert!(worst_r < 5e-8, "{model:?}: {worst_r:e}");
        assert!(
            worst_t < 5e-8 && worst_a < 2e-6,
            "{model:?}: {worst_t:e} {worst_a:e}"
        );
        assert!(max_it <= 3);
    }
    assert_eq!(
        m32.inverse(Model::ImprovedDh, &Pose::NEUTRAL).unwrap(),
        [0.0f32; 6]
    );
}
