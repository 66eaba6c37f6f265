//! The status codes of the C interface: 0 for success, a distinct negative value per
//! kind of error. The values are an interface (firmware stores and compares them): they
//! are never renumbered, and a kinematics error added later gets a new value here, until
//! then [`FLEXFIT_ERR_OTHER`]. The header `generated/include/flexfit.h` defines the
//! same macros (written by the generator from its own list; a test reads it back).

use core::ffi::{CStr, c_char};
use flexfit_generated::Error;

/// Success: the output array holds the result.
pub const FLEXFIT_OK: i32 = 0;
/// The input or the output pointer is NULL; nothing was read or written.
pub const FLEXFIT_ERR_NULL_POINTER: i32 = -1;
/// [`Error::NotFinite`]: an input is NaN or ±∞.
pub const FLEXFIT_ERR_NOT_FINITE: i32 = -2;
/// [`Error::NotRepresentable`]: sin²(a/2) + sin²(b/2) + sin²(c/2) > 1.
pub const FLEXFIT_ERR_NOT_REPRESENTABLE: i32 = -3;
/// [`Error::NotARotation`] (not returned by the entry points today).
pub const FLEXFIT_ERR_NOT_A_ROTATION: i32 = -4;
/// [`Error::FreeMirrorNotConverged`]: the free mirror's pose shift could not be inverted.
pub const FLEXFIT_ERR_FREE_MIRROR_NOT_CONVERGED: i32 = -5;
/// [`Error::NotConverged`]: Newton's method reached its iteration cap.
pub const FLEXFIT_ERR_NOT_CONVERGED: i32 = -6;
/// [`Error::SingularJacobian`]: a Jacobian is singular.
pub const FLEXFIT_ERR_SINGULAR_JACOBIAN: i32 = -7;
/// [`Error::OutsideFittedRange`]: a hinge angle leaves its pivot-shift fit's range.
pub const FLEXFIT_ERR_OUTSIDE_FITTED_RANGE: i32 = -8;
/// [`Error::Overflow`]: a non-finite number appeared inside the computation.
pub const FLEXFIT_ERR_OVERFLOW: i32 = -9;
/// [`Error::InvalidParameter`] (not returned for the generated constants).
pub const FLEXFIT_ERR_INVALID_PARAMETER: i32 = -10;
/// An error this version does not know by name (a variant added to the
/// `#[non_exhaustive]` kinematics error later).
pub const FLEXFIT_ERR_OTHER: i32 = -100;

/// Every status code with its name, in the header's order.
pub const STATUSES: [(&CStr, i32); 12] = [
    (c"FLEXFIT_OK", FLEXFIT_OK),
    (c"FLEXFIT_ERR_NULL_POINTER", FLEXFIT_ERR_NULL_POINTER),
    (c"FLEXFIT_ERR_NOT_FINITE", FLEXFIT_ERR_NOT_FINITE),
    (
        c"FLEXFIT_ERR_NOT_REPRESENTABLE",
        FLEXFIT_ERR_NOT_REPRESENTABLE,
    ),
    (c"FLEXFIT_ERR_NOT_A_ROTATION", FLEXFIT_ERR_NOT_A_ROTATION),
    (
        c"FLEXFIT_ERR_FREE_MIRROR_NOT_CONVERGED",
        FLEXFIT_ERR_FREE_MIRROR_NOT_CONVERGED,
    ),
    (c"FLEXFIT_ERR_NOT_CONVERGED", FLEXFIT_ERR_NOT_CONVERGED),
    (
        c"FLEXFIT_ERR_SINGULAR_JACOBIAN",
        FLEXFIT_ERR_SINGULAR_JACOBIAN,
    ),
    (
        c"FLEXFIT_ERR_OUTSIDE_FITTED_RANGE",
        FLEXFIT_ERR_OUTSIDE_FITTED_RANGE,
    ),
    (c"FLEXFIT_ERR_OVERFLOW", FLEXFIT_ERR_OVERFLOW),
    (
        c"FLEXFIT_ERR_INVALID_PARAMETER",
        FLEXFIT_ERR_INVALID_PARAMETER,
    ),
    (c"FLEXFIT_ERR_OTHER", FLEXFIT_ERR_OTHER),
];

/// The status code of a kinematics error.
pub fn status_of(error: &Error) -> i32 {
    match error {
        Error::NotFinite { .. } => FLEXFIT_ERR_NOT_FINITE,
        Error::NotRepresentable { .. } => FLEXFIT_ERR_NOT_REPRESENTABLE,
        Error::NotARotation => FLEXFIT_ERR_NOT_A_ROTATION,
        Error::FreeMirrorNotConverged { .. } => FLEXFIT_ERR_FREE_MIRROR_NOT_CONVERGED,
        Error::NotConverged { .. } => FLEXFIT_ERR_NOT_CONVERGED,
        Error::SingularJacobian { .. } => FLEXFIT_ERR_SINGULAR_JACOBIAN,
        Error::OutsideFittedRange { .. } => FLEXFIT_ERR_OUTSIDE_FITTED_RANGE,
        Error::Overflow { .. } => FLEXFIT_ERR_OVERFLOW,
        Error::InvalidParameter { .. } => FLEXFIT_ERR_INVALID_PARAMETER,
        _ => FLEXFIT_ERR_OTHER,
    }
}

/// The name of `status` as a static C string (`FLEXFIT_UNKNOWN_STATUS` for a value
/// that is no status code).
pub fn name(status: i32) -> &'static CStr {
    for (name, value) in STATUSES {
        if value == status {
            return name;
        }
    }
    c"FLEXFIT_UNKNOWN_STATUS"
}

/// `flexfit_status_name`: [`name`] for C.
#[unsafe(no_mangle)]
pub extern "C" fn flexfit_status_name(status: i32) -> *const c_char {
    name(status).as_ptr()
}
