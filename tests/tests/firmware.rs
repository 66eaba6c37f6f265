//! The committed generated crate as firmware on an emulated Cortex-M, bit for bit against
//! the host (the machinery, its SKIPPED rules and `FLEXFIT_REQUIRE_FIRMWARE`:
//! `firmware_harness`).
//!
//! Builds `tests/firmware` against `generated/` for `thumbv7em-none-eabihf`, runs it
//! under `qemu-system-arm` on the MPS2 boards AN386 (Cortex-M4F) and, where this QEMU
//! has it, AN500 (Cortex-M7, also an image built for its double-precision FPU), and
//! compares every result of `inverse` and `forward` (f64, and the kinematics' f32 build)
//! with the host's bit for bit.

mod firmware_harness;

use firmware_harness::{
    Design, Firmware, Images, bad_inputs, check, may_run, missing_tools, note, table, table_source,
    work_dir,
};
use flexfit_generated::{Error, MANIPULATOR, Pose};

/// Half ranges of the reference workspace (x, y, z in m; a, b, c in rad).
const LIMITS: [f64; 6] = [2.5e-3, 2.5e-3, 5e-4, 45e-3, 45e-3, 10e-3];

/// The committed crate, evaluated on the host by the same crate.
fn design() -> Design {
    Design {
        label: "flexfit-generated".into(),
        limits: LIMITS,
        random_poses: 48,
        geometry_hash: flexfit_generated::GEOMETRY_HASH,
        manipulator: MANIPULATOR,
        inverse: Box::new(flexfit_generated::inverse),
        forward: Box::new(flexfit_generated::forward),
    }
}

#[test]
fn firmware_on_emulated_cortex_m_is_bit_identical_to_the_host() {
    let name = "firmware_on_emulated_cortex_m_is_bit_identical_to_the_host";
    if !may_run(name, &missing_tools()) {
        return;
    }
    let summary = check(
        &design(),
        &Firmware::committed(),
        &work_dir(),
        "table.rs",
        Images::M4fAndM7DoubleFpu,
    );
    note(&summary);
}

#[test]
fn firmware_table_is_deterministic_and_its_workspace_entries_solve() {
    let d = design();
    let (a, b) = (table(&d), table(&d));
    assert_eq!(table_source(&a), table_source(&b));
    for p in &a.poses[..a.workspace_poses] {
        for (v, l) in p.iter().zip(LIMITS) {
            assert!(v.abs() <= l, "{p:?} outside the workspace");
        }
    }
    for s in &a.setpoints[..a.workspace_setpoints] {
        flexfit_generated::forward(s).expect("forward of a workspace set-point");
    }
    // the bad inputs give errors, not panics
    for p in bad_inputs() {
        let _: Result<_, Error> = flexfit_generated::inverse(&Pose::from_array(p));
        let _: Result<_, Error> = flexfit_generated::forward(&p);
    }
}
