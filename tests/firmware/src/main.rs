//! Test firmware for QEMU's MPS2 boards (AN386: Cortex-M4F, AN500: Cortex-M7).
//!
//! Evaluates `flexfit_generated::inverse` on every pose and `forward` on every set-point
//! of the table written by the host test, in f64 and again in f32 (the kinematics'
//! `Manipulator<f32>` with the constants rounded to f32), and prints each result as
//! exact bit patterns over semihosting (format in `shared.rs`). After each call a line
//! `ticks TAG INDEX N` gives the SysTick ticks (processor clock) the call took; under
//! QEMU's `-icount shift=0` one instruction is 1 ns of virtual time, so these convert
//! to instruction counts (the `calibrate` lines give ticks for known instruction
//! counts). A line `geometry_hash H` names the generated crate it was built with (its
//! `GEOMETRY_HASH`). Ends with `end` and a semihosting exit, so QEMU terminates.

#![no_std]
#![no_main]

mod shared;

mod table {
    include!(concat!(env!("OUT_DIR"), "/table.rs"));
}

use core::fmt::{self, Write};
use cortex_m::peripheral::SYST;
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::{ExceptionFrame, entry, exception};
use cortex_m_semihosting::{debug, hio};
use flexfit_generated::{Error, MANIPULATOR, Model, Pose};

/// Output through semihosting, one host call per line (or per full buffer).
struct Out {
    port: Option<hio::HostStream>,
    buf: [u8; 256],
    len: usize,
}

impl Out {
    fn flush(&mut self) {
        if let Some(port) = self.port.as_mut() {
            // Nothing sensible to do if the host rejects the write.
            let _ = port.write_all(&self.buf[..self.len]);
        }
        self.len = 0;
    }
}

impl Write for Out {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        for &b in s.as_bytes() {
            if self.len == self.buf.len() {
                self.flush();
            }
            self.buf[self.len] = b;
            self.len += 1;
            if b == b'\n' {
                self.flush();
            }
        }
        Ok(())
    }
}

/// SysTick ticks from `start` to now (the counter counts down, 24 bits).
fn elapsed(start: u32) -> u32 {
    start.wrapping_sub(SYST::get_current()) & 0x00ff_ffff
}

/// Runs `f`, prints its result line and its `ticks` line.
fn run<T: shared::Bits>(
    out: &mut Out,
    tag: &str,
    index: usize,
    f: impl FnOnce() -> Result<[T; 6], Error>,
) {
    let start = SYST::get_current();
    let result = core::hint::black_box(f());
    let ticks = elapsed(start);
    let _ = shared::write_result(out, tag, index, &result);
    let _ = writeln!(out, "ticks {tag} {index} {ticks}");
}

/// `2 · n` instructions (`subs`, `bne`) plus a few.
fn spin(n: u32) {
    // SAFETY: a register-only countdown loop; touches no memory.
    unsafe {
        core::arch::asm!(
            "2:",
            "subs {0}, #1",
            "bne 2b",
            inout(reg) n => _,
            options(nomem, nostack),
        );
    }
}

/// Ends the program through semihosting (QEMU exits with its status); without a
/// semihosting host, sleeps forever.
fn exit(status: debug::ExitStatus) -> ! {
    debug::exit(status);
    loop {
        cortex_m::asm::wfi();
    }
}

#[entry]
fn main() -> ! {
    let mut out = Out {
        port: hio::hstdout().ok(),
        buf: [0; 256],
        len: 0,
    };
    let Some(mut peripherals) = cortex_m::Peripherals::take() else {
        let _ = writeln!(out, "fatal: core peripherals already taken");
        exit(debug::EXIT_FAILURE);
    };
    let syst = &mut peripherals.SYST;
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(0x00ff_ffff);
    syst.clear_current();
    syst.enable_counter();

    let _ = writeln!(
        out,
        "flexfit-firmware poses {} setpoints {}",
        table::POSES.len(),
        table::SETPOINTS.len()
    );
    // which crate this image was built with: the host checks it is the one it evaluates
    let _ = writeln!(out, "geometry_hash {:016x}", flexfit_generated::GEOMETRY_HASH);

    // Instructions per tick: an empty measurement and two known loops.
    for n in [0u32, 1_000, 100_000] {
        let start = SYST::get_current();
        if n > 0 {
            spin(n);
        }
        let _ = writeln!(out, "calibrate {} {}", 2 * n, elapsed(start));
    }

    for (i, bits) in table::POSES.iter().enumerate() {
        let pose = Pose::from_array(bits.map(f64::from_bits));
        run(&mut out, "inv64", i, || {
            flexfit_generated::inverse(core::hint::black_box(&pose))
        });
    }
    for (i, bits) in table::SETPOINTS.iter().enumerate() {
        let setpoints = bits.map(f64::from_bits);
        run(&mut out, "fwd64", i, || {
            flexfit_generated::forward(core::hint::black_box(&setpoints)).map(|p| p.to_array())
        });
    }

    let m32 = shared::manipulator_f32(&MANIPULATOR);
    for (i, bits) in table::POSES.iter().enumerate() {
        let pose = Pose::from_array(bits.map(|b| f64::from_bits(b) as f32));
        run(&mut out, "inv32", i, || {
            m32.inverse(Model::ImprovedDh, core::hint::black_box(&pose))
        });
    }
    for (i, bits) in table::SETPOINTS.iter().enumerate() {
        let setpoints = bits.map(|b| f64::from_bits(b) as f32);
        run(&mut out, "fwd32", i, || {
            m32.forward(Model::ImprovedDh, core::hint::black_box(&setpoints))
                .map(|p| p.to_array())
        });
    }

    let _ = writeln!(out, "end");
    exit(debug::EXIT_SUCCESS);
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    if let Ok(mut port) = hio::hstdout() {
        let _ = writeln!(port, "panic: {info}");
    }
    exit(debug::EXIT_FAILURE);
}

#[exception]
unsafe fn HardFault(frame: &ExceptionFrame) -> ! {
    if let Ok(mut port) = hio::hstdout() {
        let _ = writeln!(port, "hard fault at pc {:#010x}", frame.pc());
    }
    exit(debug::EXIT_FAILURE);
}
