//! C interface of `flexfit-generated`: the static library `libflexfit_capi.a` behind
//! the header `generated/include/flexfit.h`, for motion firmware written in C.
//!
//! This file and `status.rs` are written by hand; `constants_f32.rs` and the header are
//! written by `cargo xtask regenerate` (CI checks them with `--check`). The entry points
//! wrap the four functions of the generated crate (f64) and evaluate the same model in
//! f32 over the generated constants rounded to f32. Each returns 0 or a negative status
//! code ([`status`]) and writes its output only on success; none allocates, panics or
//! keeps state. `no_std` on targets without an operating system (the Cortex-M builds,
//! which get a panic handler that the kinematics never reaches, see [`panic`]).

#![cfg_attr(target_os = "none", no_std)]
#![deny(unsafe_op_in_unsafe_fn)]

mod constants_f32;
pub mod status;

use flexfit_generated::{Error, Pose};
use flexfit_kinematics::Model;
use status::{FLEXFIT_ERR_NULL_POINTER, FLEXFIT_OK, status_of};

pub use constants_f32::{
    FREE_MIRROR as FREE_MIRROR_F32, MANIPULATOR as MANIPULATOR_F32,
    SET_POINT_MAP as SET_POINT_MAP_F32,
};

// A stale f32 file (regenerated from another geometry than the f64 crate) fails the build.
const _: () = assert!(constants_f32::GEOMETRY_HASH == flexfit_generated::GEOMETRY_HASH);

/// The model of the f32 entry points: the one of `flexfit_generated::inverse`/`forward`.
const MODEL: Model = Model::ImprovedDh;

/// Reads six numbers from `input`, applies `f` and writes its six results to `output`
/// on success; the status code.
///
/// # Safety
/// Each non-null pointer must point to six readable (`input`) or writable (`output`)
/// values; they may be the same array (the input is read in full first).
unsafe fn evaluate<T: Copy>(
    input: *const T,
    output: *mut T,
    f: impl FnOnce([T; 6]) -> Result<[T; 6], Error>,
) -> i32 {
    if input.is_null() || output.is_null() {
        return FLEXFIT_ERR_NULL_POINTER;
    }
    // SAFETY: the caller passes six readable values; unaligned reads cost nothing here
    // and spare a C caller with a packed struct undefined behaviour.
    let values = unsafe { input.cast::<[T; 6]>().read_unaligned() };
    match f(values) {
        Ok(result) => {
            // SAFETY: the caller passes six writable values.
            unsafe { output.cast::<[T; 6]>().write_unaligned(result) };
            FLEXFIT_OK
        }
        Err(e) => status_of(&e),
    }
}

/// `int32_t flexfit_inverse(const double pose[6], double setpoints[6])`: the set-points
/// (m) for a pose (x, y, z in m; a, b, c in rad), mirror held
/// (`flexfit_generated::inverse`).
///
/// # Safety
/// `pose` and `setpoints` are null or point to six `double`s (readable, writable).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn flexfit_inverse(pose: *const f64, setpoints: *mut f64) -> i32 {
    // SAFETY: forwarded from the caller.
    unsafe {
        evaluate(pose, setpoints, |p| {
            flexfit_generated::inverse(&Pose::from_array(p))
        })
    }
}

/// `int32_t flexfit_forward(const double setpoints[6], double pose[6])`: the pose (m,
/// rad) for set-points (m), mirror held (`flexfit_generated::forward`).
///
/// # Safety
/// As [`flexfit_inverse`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn flexfit_forward(setpoints: *const f64, pose: *mut f64) -> i32 {
    // SAFETY: forwarded from the caller.
    unsafe {
        evaluate(setpoints, pose, |a| {
            flexfit_generated::forward(&a).map(|p| p.to_array())
        })
    }
}

/// `int32_t flexfit_inverse_free_mirror(const double pose[6], double setpoints[6])`:
/// the set-points (m) that put a free mirror at a pose (m, rad)
/// (`flexfit_generated::inverse_free_mirror`).
///
/// # Safety
/// As [`flexfit_inverse`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn flexfit_inverse_free_mirror(pose: *const f64, setpoints: *mut f64) -> i32 {
    // SAFETY: forwarded from the caller.
    unsafe {
        evaluate(pose, setpoints, |p| {
            flexfit_generated::inverse_free_mirror(&Pose::from_array(p))
        })
    }
}

/// `int32_t flexfit_forward_free_mirror(const double setpoints[6], double pose[6])`:
/// the pose (m, rad) of a free mirror at set-points (m)
/// (`flexfit_generated::forward_free_mirror`).
///
/// # Safety
/// As [`flexfit_inverse`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn flexfit_forward_free_mirror(setpoints: *const f64, pose: *mut f64) -> i32 {
    // SAFETY: forwarded from the caller.
    unsafe {
        evaluate(setpoints, pose, |a| {
            flexfit_generated::forward_free_mirror(&a).map(|p| p.to_array())
        })
    }
}

/// `flexfit_generated::inverse` in f32: by [`SET_POINT_MAP_F32`] (through the generated
/// straight-line correction) inside its box, else the model over [`MANIPULATOR_F32`].
fn inverse_f32(pose: &Pose<f32>) -> Result<[f32; 6], flexfit_kinematics::Error> {
    if let Some(map) = &SET_POINT_MAP_F32 {
        let r = map.inverse_with(&MANIPULATOR_F32, pose, |u| {
            flexfit_generated::set_point_correction(&map.coefficients, u)
        })?;
        if let Some(r) = r {
            return Ok(r);
        }
    }
    MANIPULATOR_F32.inverse(MODEL, pose)
}

/// `flexfit_generated::forward` in f32 (see [`inverse_f32`]).
fn forward_f32(actuators: &[f32; 6]) -> Result<Pose<f32>, flexfit_kinematics::Error> {
    if let Some(map) = &SET_POINT_MAP_F32 {
        let found = map.forward_with(
            &MANIPULATOR_F32,
            actuators,
            |v| flexfit_generated::set_point_start(&map.start.coefficients, v),
            |u| flexfit_generated::set_point_correction(&map.coefficients, u),
            |u| flexfit_generated::set_point_gradient(&map.coefficients, u),
        )?;
        if let Some(p) = found {
            return Ok(p);
        }
    }
    MANIPULATOR_F32.forward(MODEL, actuators)
}

/// `int32_t flexfit_inverse_f32(const float pose[6], float setpoints[6])`:
/// [`flexfit_inverse`] in f32 over [`MANIPULATOR_F32`] and [`SET_POINT_MAP_F32`].
///
/// # Safety
/// `pose` and `setpoints` are null or point to six `float`s (readable, writable).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn flexfit_inverse_f32(pose: *const f32, setpoints: *mut f32) -> i32 {
    // SAFETY: forwarded from the caller.
    unsafe { evaluate(pose, setpoints, |p| inverse_f32(&Pose::from_array(p))) }
}

/// `int32_t flexfit_forward_f32(const float setpoints[6], float pose[6])`:
/// [`flexfit_forward`] in f32 over [`MANIPULATOR_F32`].
///
/// # Safety
/// As [`flexfit_inverse_f32`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn flexfit_forward_f32(setpoints: *const f32, pose: *mut f32) -> i32 {
    // SAFETY: forwarded from the caller.
    unsafe { evaluate(setpoints, pose, |a| forward_f32(&a).map(|p| p.to_array())) }
}

/// `int32_t flexfit_inverse_free_mirror_f32(const float pose[6], float setpoints[6])`:
/// [`flexfit_inverse_free_mirror`] in f32 (the held pose by [`FREE_MIRROR_F32`], then
/// [`flexfit_inverse_f32`]'s model).
///
/// # Safety
/// As [`flexfit_inverse_f32`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn flexfit_inverse_free_mirror_f32(
    pose: *const f32,
    setpoints: *mut f32,
) -> i32 {
    // SAFETY: forwarded from the caller.
    unsafe {
        evaluate(pose, setpoints, |p| {
            let held = FREE_MIRROR_F32.held_pose(&Pose::from_array(p))?;
            inverse_f32(&held)
        })
    }
}

/// `int32_t flexfit_forward_free_mirror_f32(const float setpoints[6], float pose[6])`:
/// [`flexfit_forward_free_mirror`] in f32 ([`flexfit_forward_f32`] plus the pose
/// shift of [`FREE_MIRROR_F32`]).
///
/// # Safety
/// As [`flexfit_inverse_f32`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn flexfit_forward_free_mirror_f32(
    setpoints: *const f32,
    pose: *mut f32,
) -> i32 {
    // SAFETY: forwarded from the caller.
    unsafe {
        evaluate(setpoints, pose, |a| {
            let held = forward_f32(&a)?;
            FREE_MIRROR_F32.free_pose(&held).map(|p| p.to_array())
        })
    }
}

/// `uint64_t flexfit_geometry_hash(void)`: FNV-1a 64 of the bytes of the geometry file
/// the library was generated from (`FLEXFIT_GEOMETRY_HASH` of its header).
#[unsafe(no_mangle)]
pub extern "C" fn flexfit_geometry_hash() -> u64 {
    flexfit_generated::GEOMETRY_HASH
}

/// Firmware builds need a panic handler. The kinematics never panics (property tests
/// over arbitrary bit patterns, here and in the kinematics), but the compiler keeps a
/// few index checks it cannot prove in range (the C firmware test counts their call
/// sites in the linked image). Should one ever fail, the handler executes a permanently
/// undefined instruction: a HardFault, which the firmware's fault handler takes (to stop
/// the axes safely) instead of a servo interrupt that never returns.
#[cfg(target_os = "none")]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    #[cfg(target_arch = "arm")]
    // SAFETY: `udf` touches no memory; it raises the UsageFault/HardFault exception.
    unsafe {
        core::arch::asm!("udf #0", options(nomem, nostack, noreturn));
    }
    #[cfg(not(target_arch = "arm"))]
    loop {
        core::hint::spin_loop();
    }
}
