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
// with the parameter types `f32_params` names through `super`
use flexfit_generated::{ArmParams, Error, HingeShift, LoadCorrection, Manipulator};

// The f64 → f32 rounding of the kinematics crate's own f32 tests, so that the
// firmware, the host and those tests round the parameters with one piece of code.
#[path = "../../../kinematics/tests/common/f32_params.rs"]
mod f32_params;
pub use f32_params::manipulator_f32;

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
