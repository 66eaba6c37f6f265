#![allow(clippy::needless_range_loop)]
//! The kinematics never allocates: a counting global allocator sees nothing.

mod common;

#[path = "common/counting_alloc.rs"]
mod counting_alloc;

use common::*;
use counting_alloc::allocations_during;
use flexfit_kinematics::{Model, Pose};

#[test]
fn inverse_and_forward_do_not_allocate() {
    let m = reference();
    let m32 = manipulator_f32(&m);
    let mut rng = Rng::new(3);
    let poses: Vec<Pose> = (0..200)
        .map(|_| workspace_pose(core::array::from_fn(|_| rng.sym())))
        .chain([
            Pose::new(f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0),
            Pose::new(1.0, 0.0, 0.0, 3.0, 3.0, 3.0),
        ])
        .collect();
    let mut results = Vec::with_capacity(poses.len() * 6);
    let mut ok = 0usize;

    let ((), allocations) = allocations_during(|| {
        for p in &poses {
            for model in [Model::FirstOrder, Model::BasicDh, Model::ImprovedDh] {
                let inv = m.inverse_with_stats(model, p);
                if let Ok(s) = &inv {
                    let fwd = m.forward_with_stats(model, &s.actuators);
                    ok += fwd.is_ok() as usize;
                    let p32 = Pose::from_array(p.to_array().map(|v| v as f32));
                    ok += m32.inverse(model, &p32).is_ok() as usize;
                }
                results.push(inv.is_ok());
            }
        }
        let _ = m.validate();
        // the general path of other joint sequences
        for seq in [STRUT_XY, STRUT_YX, BASE_YX] {
            let h = with_load_correction(&hexapod(seq));
            for c in 0..16u32 {
                let u = core::array::from_fn(|k| if (c >> k) & 1 == 1 { 0.7 } else { -0.7 });
                for model in [Model::FirstOrder, Model::BasicDh, Model::ImprovedDh] {
                    if let Ok(s) = h.inverse_with_stats(model, &hexapod_pose(u)) {
                        ok += h.forward_with_stats(model, &s.actuators).is_ok() as usize;
                        let _ = h.arms[0].chain_transform(true, &s.joints[0]);
                    }
                }
            }
            let _ = h.validate();
        }
    });

    assert_eq!(allocations, 0);
    assert!(ok > 1100, "the calls must actually have run ({ok})");
    assert_eq!(results.len(), poses.len() * 3);
}
