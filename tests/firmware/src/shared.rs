//! Code shared by the firmware and the host test (`tests/tests/firmware.rs` includes
//! this file with `#[path]`), so that both sides format results and convert parameters
//! with the same code.
//!
//! One result is one line:
//! `TAG INDEX ok H H H H H H` with `H` the hex bit pattern of each of the six numbers
//! (16 digits for f64, 8 for f32), or `TAG INDEX err DEBUG` with the error's `Debug`
//! text (its numbers printed by core's shortest round-trip formatting, so exact too).
//! TAG is `inv64`, `fwd64`, `inv32` or `fwd32`.

use core::fmt::{self, Write};
use flexfit_generated::{ArmParams, Error, HingeShift, LoadCorrection, Manipulator};

/// A number printed as its exact bit pattern.
pub trait Bits: Copy {
    /// Writes ` ` and the bit pattern in hex (fixed width).
    fn write_bits(self, w: &mut dyn Write) -> fmt::Result;
}

impl Bits for f64 {
    fn write_bits(self, w: &mut dyn Write) -> fmt::Result {
        write!(w, " {:016x}", self.to_bits())
    }
}

impl Bits for f32 {
    fn write_bits(self, w: &mut dyn Write) -> fmt::Result {
        write!(w, " {:08x}", self.to_bits())
    }
}

/// Writes one result line (with the trailing newline).
pub fn write_result<T: Bits>(
    w: &mut dyn Write,
    tag: &str,
    index: usize,
    result: &Result<[T; 6], Error>,
) -> fmt::Result {
    write!(w, "{tag} {index}")?;
    match result {
        Ok(values) => {
            w.write_str(" ok")?;
            for &v in values {
                v.write_bits(w)?;
            }
        }
        Err(e) => write!(w, " err {e:?}")?,
    }
    w.write_str("\n")
}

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
            }),
            load_correction: LoadCorrection {
                coefficients: a.load_correction.coefficients.map(|x| x as f32),
                degree: a.load_correction.degree,
                inverse_scale: a.load_correction.inverse_scale as f32,
            },
        }),
    }
}
