//! The f64 parameters rounded to f32, one copy for the kinematics tests
//! (`common` re-exports it) and the firmware test (`tests/firmware/src/shared.rs`
//! includes this file with `#[path]`), so that the f32 results compared there
//! and here come from the same f32 parameters. That is why it names the
//! parameter types through `super` (each including module imports them from
//! the crate it uses) and needs nothing but `core`.

use super::{ArmParams, HingeShift, LoadCorrection, Manipulator};

/// The f64 manipulator rounded to f32, field by field (round to nearest).
pub fn manipulator_f32(m: &Manipulator<f64>) -> Manipulator<f32> {
    let v3 = |v: [f64; 3]| v.map(|x| x as f32);
    Manipulator {
        arms: m.arms.map(|a| ArmParams {
            base: v3(a.base),
            attach: v3(a.attach),
            frame: a.frame.map(v3),
            base_frame: a.base_frame.map(v3),
            lengths: a.lengths.map(|x| x as f32),
            hinges: a.hinges.map(|h| HingeShift {
                coefficients: h.coefficients.map(|c| c.map(|x| x as f32)),
                degree: h.degree,
                range: h.range.map(|x| x as f32),
                parasitic: {
                    let mut p = HingeShift::<f32>::IDEAL.parasitic;
                    p.coefficients = h.parasitic.coefficients.map(|c| c.map(|x| x as f32));
                    p.degree = h.parasitic.degree;
                    p
                },
            }),
            load_correction: LoadCorrection {
                coefficients: a.load_correction.coefficients.map(|x| x as f32),
                degree: a.load_correction.degree,
                inverse_scale: a.load_correction.inverse_scale as f32,
            },
            sequence: a.sequence,
        }),
    }
}
