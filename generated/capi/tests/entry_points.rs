//! The C entry points called from Rust through the rlib: status codes (stable values,
//! the header's), null pointers, outputs untouched on error, results bit for bit those
//! of the generated crate (f64) and of the kinematics over the constants rounded to f32
//! by the kinematics tests' own conversion (f32), the f32 constants themselves, and
//! arbitrary bit patterns.

mod common;

use common::{
    firmware_table, forward32, free_mirror_f32, inverse32, manipulator_f32, set_point_map_f32,
    workspace_root,
};
use flexfit_capi::status::*;
use flexfit_capi::*;
use flexfit_generated::{Error, FREE_MIRROR, GEOMETRY_HASH, MANIPULATOR, Pose};
use proptest::prelude::*;
use std::collections::BTreeMap;

type F64Fn = unsafe extern "C" fn(*const f64, *mut f64) -> i32;
type F32Fn = unsafe extern "C" fn(*const f32, *mut f32) -> i32;

const F64: [(&str, F64Fn); 4] = [
    ("flexfit_inverse", flexfit_inverse),
    ("flexfit_forward", flexfit_forward),
    ("flexfit_inverse_free_mirror", flexfit_inverse_free_mirror),
    ("flexfit_forward_free_mirror", flexfit_forward_free_mirror),
];
const F32: [(&str, F32Fn); 4] = [
    ("flexfit_inverse_f32", flexfit_inverse_f32),
    ("flexfit_forward_f32", flexfit_forward_f32),
    (
        "flexfit_inverse_free_mirror_f32",
        flexfit_inverse_free_mirror_f32,
    ),
    (
        "flexfit_forward_free_mirror_f32",
        flexfit_forward_free_mirror_f32,
    ),
];

/// A NaN with a payload no computation produces: marks an output slot as unwritten.
const MARK64: f64 = f64::from_bits(0x7ff8_dead_0000_beef);
const MARK32: f32 = f32::from_bits(0x7fc0_beef);

fn call64(f: F64Fn, input: [f64; 6]) -> (i32, [f64; 6]) {
    let mut out = [MARK64; 6];
    // SAFETY: six readable and six writable doubles.
    let status = unsafe { f(input.as_ptr(), out.as_mut_ptr()) };
    (status, out)
}

fn call32(f: F32Fn, input: [f32; 6]) -> (i32, [f32; 6]) {
    let mut out = [MARK32; 6];
    // SAFETY: six readable and six writable floats.
    let status = unsafe { f(input.as_ptr(), out.as_mut_ptr()) };
    (status, out)
}

fn untouched64(out: &[f64; 6]) -> bool {
    out.iter().all(|v| v.to_bits() == MARK64.to_bits())
}

fn untouched32(out: &[f32; 6]) -> bool {
    out.iter().all(|v| v.to_bits() == MARK32.to_bits())
}

/// The `#define NAME VALUE` lines of the committed header.
fn header_defines() -> BTreeMap<String, String> {
    let path = workspace_root().join("generated/include/flexfit.h");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .filter_map(|l| l.strip_prefix("#define "))
        .filter_map(|l| l.split_once(' '))
        .map(|(k, v)| (k.to_owned(), v.trim().to_owned()))
        .collect()
}

#[test]
fn status_codes_keep_their_values_and_the_header_has_the_same() {
    // The values are an interface: written out here, never renumbered.
    let stable = [
        ("FLEXFIT_OK", 0),
        ("FLEXFIT_ERR_NULL_POINTER", -1),
        ("FLEXFIT_ERR_NOT_FINITE", -2),
        ("FLEXFIT_ERR_NOT_REPRESENTABLE", -3),
        ("FLEXFIT_ERR_NOT_A_ROTATION", -4),
        ("FLEXFIT_ERR_FREE_MIRROR_NOT_CONVERGED", -5),
        ("FLEXFIT_ERR_NOT_CONVERGED", -6),
        ("FLEXFIT_ERR_SINGULAR_JACOBIAN", -7),
        ("FLEXFIT_ERR_OUTSIDE_FITTED_RANGE", -8),
        ("FLEXFIT_ERR_OVERFLOW", -9),
        ("FLEXFIT_ERR_INVALID_PARAMETER", -10),
        ("FLEXFIT_ERR_OTHER", -100),
    ];
    let lib: Vec<(String, i32)> = STATUSES
        .iter()
        .map(|(n, v)| (n.to_str().unwrap().to_owned(), *v))
        .collect();
    let stable_owned: Vec<(String, i32)> =
        stable.iter().map(|(n, v)| (n.to_string(), *v)).collect();
    assert_eq!(lib, stable_owned);
    let defines = header_defines();
    let in_header: Vec<(String, i32)> = defines
        .iter()
        .filter(|(k, _)| *k == "FLEXFIT_OK" || k.starts_with("FLEXFIT_ERR_"))
        .map(|(k, v)| {
            let v = v.trim_start_matches('(').trim_end_matches(')');
            (k.clone(), v.parse().unwrap_or_else(|_| panic!("{k} = {v}")))
        })
        .collect();
    let mut sorted = stable_owned.clone();
    sorted.sort();
    assert_eq!(in_header, sorted, "flexfit.h's status macros");
    for (name, value) in stable {
        // SAFETY: flexfit_status_name returns a static NUL-terminated string.
        let got = unsafe { std::ffi::CStr::from_ptr(flexfit_status_name(value)) };
        assert_eq!(got.to_str().unwrap(), name);
    }
    for value in [1, -11, -99, i32::MIN] {
        assert_eq!(
            status::name(value).to_str().unwrap(),
            "FLEXFIT_UNKNOWN_STATUS"
        );
    }
}

#[test]
fn hash_and_version_are_the_generated_crates() {
    assert_eq!(flexfit_geometry_hash(), GEOMETRY_HASH);
    let defines = header_defines();
    assert_eq!(
        defines["FLEXFIT_GEOMETRY_HASH"],
        format!("UINT64_C(0x{GEOMETRY_HASH:016x})")
    );
    assert_eq!(
        defines["FLEXFIT_VERSION"],
        format!("\"{}\"", env!("CARGO_PKG_VERSION"))
    );
    assert_eq!(
        defines["FLEXFIT_VERSION_MAJOR"],
        env!("CARGO_PKG_VERSION_MAJOR")
    );
    assert_eq!(
        defines["FLEXFIT_VERSION_MINOR"],
        env!("CARGO_PKG_VERSION_MINOR")
    );
    assert_eq!(
        defines["FLEXFIT_VERSION_PATCH"],
        env!("CARGO_PKG_VERSION_PATCH")
    );
}

#[test]
fn f32_constants_are_the_f64_constants_rounded_to_nearest() {
    // Debug prints every number in its shortest round-trip form and tells −0 from +0,
    // so equal texts are equal bits.
    assert_eq!(
        format!("{MANIPULATOR_F32:?}"),
        format!("{:?}", manipulator_f32(&MANIPULATOR))
    );
    assert_eq!(
        format!("{FREE_MIRROR_F32:?}"),
        format!("{:?}", free_mirror_f32(&FREE_MIRROR))
    );
    // round to nearest, checked against the neighbours of each written value
    let nearest = |x: f64, r: f32| {
        let d = |v: f32| (f64::from(v) - x).abs();
        let (below, above) = (r.next_down(), r.next_up());
        d(r) <= d(below) && d(r) <= d(above)
    };
    for (a64, a32) in MANIPULATOR.arms.iter().zip(&MANIPULATOR_F32.arms) {
        for (x, r) in a64.lengths.iter().zip(a32.lengths) {
            assert!(nearest(*x, r), "{x:e} → {r:e}");
        }
        for (h64, h32) in a64.hinges.iter().zip(&a32.hinges) {
            for (c64, c32) in h64.coefficients.iter().zip(&h32.coefficients) {
                for (x, r) in c64.iter().zip(c32) {
                    assert!(nearest(*x, *r), "{x:e} → {r:e}");
                }
            }
        }
    }
}

#[test]
fn null_pointers_give_their_code_and_write_nothing() {
    let zero64 = [0.0f64; 6];
    let zero32 = [0.0f32; 6];
    for (name, f) in F64 {
        let mut out = [MARK64; 6];
        // SAFETY: null pointers are part of the contract; the others are valid.
        unsafe {
            assert_eq!(
                f(std::ptr::null(), out.as_mut_ptr()),
                FLEXFIT_ERR_NULL_POINTER,
                "{name}"
            );
            assert_eq!(
                f(zero64.as_ptr(), std::ptr::null_mut()),
                FLEXFIT_ERR_NULL_POINTER,
                "{name}"
            );
            assert_eq!(
                f(std::ptr::null(), std::ptr::null_mut()),
                FLEXFIT_ERR_NULL_POINTER,
                "{name}"
            );
        }
        assert!(untouched64(&out), "{name}");
    }
    for (name, f) in F32 {
        let mut out = [MARK32; 6];
        // SAFETY: as above.
        unsafe {
            assert_eq!(
                f(std::ptr::null(), out.as_mut_ptr()),
                FLEXFIT_ERR_NULL_POINTER,
                "{name}"
            );
            assert_eq!(
                f(zero32.as_ptr(), std::ptr::null_mut()),
                FLEXFIT_ERR_NULL_POINTER,
                "{name}"
            );
        }
        assert!(untouched32(&out), "{name}");
    }
}

#[test]
fn errors_give_their_kinds_code_and_leave_the_output_untouched() {
    let z = 0.0;
    // NaN or ±∞ anywhere: NOT_FINITE, for every entry point and precision
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for k in 0..6 {
            let mut input = [z; 6];
            input[k] = bad;
            for (name, f) in F64 {
                let (status, out) = call64(f, input);
                assert_eq!(status, FLEXFIT_ERR_NOT_FINITE, "{name} {input:?}");
                assert!(untouched64(&out), "{name}");
            }
            for (name, f) in F32 {
                let (status, out) = call32(f, input.map(|v| v as f32));
                assert_eq!(status, FLEXFIT_ERR_NOT_FINITE, "{name} {input:?}");
                assert!(untouched32(&out), "{name}");
            }
        }
    }
    // a rotation with sin²(a/2) + sin²(b/2) + sin²(c/2) = 3 sin²(1.5) ≈ 2.98 > 1
    let rotation = [z, z, z, 3.0, 3.0, 3.0];
    assert!(3.0 * (1.5f64).sin().powi(2) > 1.0);
    let (status, out) = call64(flexfit_inverse, rotation);
    assert_eq!(status, FLEXFIT_ERR_NOT_REPRESENTABLE);
    assert!(untouched64(&out));
    // the free mirror's shift is inverted first, and fails its own way that far out
    let (status, out) = call64(flexfit_inverse_free_mirror, rotation);
    assert!(status < 0 && untouched64(&out), "{status}");
    let (status, out) = call32(flexfit_inverse_f32, rotation.map(|v| v as f32));
    assert_eq!(status, FLEXFIT_ERR_NOT_REPRESENTABLE);
    assert!(untouched32(&out));
    // every error of the table's inputs: the code of the Rust error, output untouched
    let t = firmware_table::table();
    let mut seen = BTreeMap::new();
    for p in &t.poses {
        let (status, out) = call64(flexfit_inverse, *p);
        match flexfit_generated::inverse(&Pose::from_array(*p)) {
            Ok(a) => assert_eq!(out.map(f64::to_bits), a.map(f64::to_bits)),
            Err(e) => {
                assert_eq!(status, status_of(&e), "{p:?}: {e}");
                assert!(untouched64(&out));
                *seen.entry(status).or_insert(0) += 1;
            }
        }
    }
    for a in &t.setpoints {
        let (status, out) = call64(flexfit_forward, *a);
        match flexfit_generated::forward(a) {
            Ok(p) => assert_eq!(out.map(f64::to_bits), p.to_array().map(f64::to_bits)),
            Err(e) => {
                assert_eq!(status, status_of(&e), "{a:?}: {e}");
                assert!(untouched64(&out));
                *seen.entry(status).or_insert(0) += 1;
            }
        }
    }
    assert!(
        seen.len() >= 3,
        "the table's bad inputs give several kinds: {seen:?}"
    );
}

#[test]
fn status_of_names_each_kinematics_error_kind() {
    let cases = [
        (Error::NotFinite { what: "pose.x" }, FLEXFIT_ERR_NOT_FINITE),
        (
            Error::NotRepresentable {
                sum_of_squares: 2.0,
            },
            FLEXFIT_ERR_NOT_REPRESENTABLE,
        ),
        (Error::NotARotation, FLEXFIT_ERR_NOT_A_ROTATION),
        (
            Error::FreeMirrorNotConverged {
                iterations: 8,
                change: 1.0,
            },
            FLEXFIT_ERR_FREE_MIRROR_NOT_CONVERGED,
        ),
        (
            Error::NotConverged {
                arm: Some(1),
                iterations: 8,
                residual: 1.0,
            },
            FLEXFIT_ERR_NOT_CONVERGED,
        ),
        (
            Error::SingularJacobian {
                arm: None,
                determinant: 0.0,
                threshold: 1e-16,
            },
            FLEXFIT_ERR_SINGULAR_JACOBIAN,
        ),
        (
            Error::OutsideFittedRange {
                arm: 1,
                joint: 1,
                angle: 1.0,
                range: [-0.3, 0.3],
            },
            FLEXFIT_ERR_OUTSIDE_FITTED_RANGE,
        ),
        (Error::Overflow { arm: None }, FLEXFIT_ERR_OVERFLOW),
        (
            Error::InvalidParameter {
                arm: 1,
                what: "lengths",
            },
            FLEXFIT_ERR_INVALID_PARAMETER,
        ),
    ];
    for (e, code) in cases {
        assert_eq!(status_of(&e), code, "{e:?}");
    }
}

#[test]
fn f32_set_point_map_is_the_f64_map_rounded_to_nearest() {
    assert_eq!(SET_POINT_MAP_F32, set_point_map_f32());
    let (m64, m32) = (
        flexfit_generated::SET_POINT_MAP.unwrap(),
        SET_POINT_MAP_F32.unwrap(),
    );
    assert_eq!((m64.weights, m64.degree), (m32.weights, m32.degree));
    let nearest = |x: f64, r: f32| r == x as f32;
    let pairs = m64.coefficients.0.iter().zip(&m32.coefficients.0);
    let start = m64
        .start
        .coefficients
        .0
        .iter()
        .zip(&m32.start.coefficients.0);
    for (c64, c32) in pairs {
        for (p64, p32) in c64.iter().zip(c32) {
            for l in 0..2 {
                assert!(nearest(p64.0[l], p32.0[l]), "{:e}", p64.0[l]);
            }
        }
    }
    for (c64, c32) in start {
        for (p64, p32) in c64.iter().zip(c32) {
            for l in 0..2 {
                assert!(nearest(p64.0[l], p32.0[l]), "{:e}", p64.0[l]);
            }
        }
    }
    for (x, r) in m64.inv_half_range.iter().zip(m32.inv_half_range) {
        assert!(nearest(*x, r));
    }
}

#[test]
fn results_are_the_rust_functions_bit_for_bit_and_in_place_works() {
    let t = firmware_table::table();
    let m32 = manipulator_f32(&MANIPULATOR);
    let fm32 = free_mirror_f32(&FREE_MIRROR);
    let (mut worst_inv, mut worst_ifm) = (0.0f64, 0.0f64);
    for p in &t.poses[..t.workspace_poses] {
        let pose = Pose::from_array(*p);
        let p32 = p.map(|v| v as f32);
        let (s, inv) = call64(flexfit_inverse, *p);
        assert_eq!(s, FLEXFIT_OK);
        assert_eq!(
            inv.map(f64::to_bits),
            flexfit_generated::inverse(&pose).unwrap().map(f64::to_bits)
        );
        let (s, ifm) = call64(flexfit_inverse_free_mirror, *p);
        assert_eq!(s, FLEXFIT_OK);
        let want = flexfit_generated::inverse_free_mirror(&pose).unwrap();
        assert_eq!(ifm.map(f64::to_bits), want.map(f64::to_bits));
        let (s, inv32) = call32(flexfit_inverse_f32, p32);
        assert_eq!(s, FLEXFIT_OK);
        assert_eq!(Ok(inv32), inverse32(&m32, &Pose::from_array(p32)));
        let (s, ifm32) = call32(flexfit_inverse_free_mirror_f32, p32);
        assert_eq!(s, FLEXFIT_OK);
        let held = fm32.held_pose(&Pose::from_array(p32)).unwrap();
        assert_eq!(Ok(ifm32), inverse32(&m32, &held));
        for k in 0..6 {
            worst_inv = worst_inv.max((inv[k] - f64::from(inv32[k])).abs());
            worst_ifm = worst_ifm.max((ifm[k] - f64::from(ifm32[k])).abs());
        }
        // the same array as input and output
        let mut both = *p;
        // SAFETY: one array of six doubles, read in full before it is written.
        let s = unsafe { flexfit_inverse(both.as_ptr(), both.as_mut_ptr()) };
        assert_eq!(
            (s, both.map(f64::to_bits)),
            (FLEXFIT_OK, inv.map(f64::to_bits))
        );
    }
    // the f32 entry points compute the f64 ones' function: within the kinematics' own
    // f32 bound (kinematics/tests/f32.rs: 5e-8 m in the set-points)
    assert!(
        worst_inv < 5e-8 && worst_ifm < 5e-8,
        "{worst_inv:e} {worst_ifm:e}"
    );
    let mut worst_fwd = [0.0f64; 2];
    for a in &t.setpoints[..t.workspace_setpoints] {
        let a32 = a.map(|v| v as f32);
        for (f64_fn, f32_fn) in [
            (flexfit_forward as F64Fn, flexfit_forward_f32 as F32Fn),
            (flexfit_forward_free_mirror, flexfit_forward_free_mirror_f32),
        ] {
            let (s64, p64) = call64(f64_fn, *a);
            let (s32, p32) = call32(f32_fn, a32);
            assert_eq!((s64, s32), (FLEXFIT_OK, FLEXFIT_OK));
            for k in 0..6 {
                let w = &mut worst_fwd[usize::from(k >= 3)];
                *w = w.max((p64[k] - f64::from(p32[k])).abs());
            }
        }
        let (_, p) = call64(flexfit_forward_free_mirror, *a);
        let want = flexfit_generated::forward_free_mirror(a)
            .unwrap()
            .to_array();
        assert_eq!(p.map(f64::to_bits), want.map(f64::to_bits));
        let (_, p32) = call32(flexfit_forward_f32, a32);
        assert_eq!(Ok(p32), forward32(&m32, &a32).map(|p| p.to_array()));
    }
    // kinematics/tests/f32.rs: FK in f32 within 5e-8 m, 2e-6 rad
    assert!(worst_fwd[0] < 5e-8 && worst_fwd[1] < 2e-6, "{worst_fwd:?}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Any bit pattern: 0 with six finite outputs, or a negative code with the output
    /// untouched; never a panic.
    #[test]
    fn arbitrary_bit_patterns_give_a_result_or_a_code(bits in prop::array::uniform6(any::<u64>())) {
        let input = bits.map(f64::from_bits);
        for (name, f) in F64 {
            let (status, out) = call64(f, input);
            if status == FLEXFIT_OK {
                prop_assert!(out.iter().all(|v| v.is_finite()), "{}", name);
            } else {
                prop_assert!(status < 0 && untouched64(&out), "{} {}", name, status);
            }
        }
        let input = bits.map(|b| f32::from_bits(b as u32));
        for (name, f) in F32 {
            let (status, out) = call32(f, input);
            if status == FLEXFIT_OK {
                prop_assert!(out.iter().all(|v| v.is_finite()), "{}", name);
            } else {
                prop_assert!(status < 0 && untouched32(&out), "{} {}", name, status);
            }
        }
    }
}
