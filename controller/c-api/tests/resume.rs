//! The C ABI after a pause in the caller's loop, called from Rust as a C caller would.

use space_arm_controller::{
    SpaceArmController, SpaceArmResult, space_arm_controller_destroy, space_arm_controller_diagnostics,
    space_arm_controller_from_toml, space_arm_controller_start, space_arm_controller_step,
};
use std::ffi::CString;
use std::path::Path;

const JOINTS: usize = 6;

/// A handle of S1's law, started at t = 0 with the arm at rest (q = 0).
fn started_s1() -> *mut SpaceArmController {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/s1.toml");
    let toml = CString::new(std::fs::read_to_string(&path).expect("read scenarios/s1.toml")).unwrap();
    let mut handle: *mut SpaceArmController = std::ptr::null_mut();
    let mut error = [0 as std::ffi::c_char; 512];
    // SAFETY: a NUL-terminated string, a valid out pointer and an error buffer of its length.
    let built = unsafe { space_arm_controller_from_toml(toml.as_ptr(), &mut handle, error.as_mut_ptr(), error.len()) };
    assert_eq!(built, SpaceArmResult::Ok);
    let (q0, mut tau, mut status) = ([0.0; JOINTS], [0.0; JOINTS], 0u32);
    // SAFETY: a live handle; q0 and tau of JOINTS values; status and error valid for writes.
    let started = unsafe {
        space_arm_controller_start(
            handle,
            0.0,
            q0.as_ptr(),
            JOINTS,
            tau.as_mut_ptr(),
            JOINTS,
            &mut status,
            error.as_mut_ptr(),
            error.len(),
        )
    };
    assert_eq!(started, SpaceArmResult::Ok);
    handle
}

/// One step at `t` with q = 0: (status, torque).
fn step(handle: *mut SpaceArmController, t: f64) -> (u32, [f64; JOINTS]) {
    let (q, mut tau) = ([0.0; JOINTS], [f64::NAN; JOINTS]);
    // SAFETY: a live handle used by this thread only; q and tau of JOINTS values.
    let status = unsafe { space_arm_controller_step(handle, t, q.as_ptr(), JOINTS, tau.as_mut_ptr(), JOINTS) };
    (status, tau)
}

#[test]
fn resumes_after_a_one_and_a_half_second_gap() {
    use ipc_types::status::{REJECTED_MASK, REJECTED_OUT_OF_ORDER};
    // The caller's loop stalled for 1.5 s. After a gap over 1 s the law re-synchronises on 3
    // consecutive in-order samples at most 1 s apart: the first 2 get the safe output, then it
    // steps again (before, every later sample was rejected as out of order until reset).
    let handle = started_s1();
    let (status, _) = step(handle, 0.001);
    assert_eq!(status & REJECTED_MASK, 0, "{status:#x}");
    for k in 0..100u32 {
        let t = 1.5 + f64::from(k) * 0.001;
        let (status, tau) = step(handle, t);
        if k < 2 {
            assert_eq!(status & REJECTED_MASK, REJECTED_OUT_OF_ORDER, "k = {k}: {status:#x}");
            assert!(tau.iter().all(|v| v.to_bits() == 0), "k = {k}: not the safe output {tau:?}");
        } else {
            assert_eq!(
                status & (REJECTED_MASK | space_arm_controller::SPACE_ARM_CALL_FAILED),
                0,
                "k = {k}: {status:#x}"
            );
            assert!(tau.iter().all(|v| v.is_finite()) && tau.iter().any(|v| *v != 0.0), "k = {k}: {tau:?}");
        }
    }
    let mut diagnostics = std::mem::MaybeUninit::uninit();
    // SAFETY: a live handle and a struct valid for a write.
    let read = unsafe { space_arm_controller_diagnostics(handle, diagnostics.as_mut_ptr()) };
    assert_eq!(read, SpaceArmResult::Ok);
    // SAFETY: written by the call above, which returned Ok.
    let diagnostics = unsafe { diagnostics.assume_init() };
    // The start, the step at 1 ms and the 98 after re-synchronising; only the 2 out of order rejected.
    assert_eq!((diagnostics.steps, diagnostics.rejections), (100, 2));
    // SAFETY: a live handle, not used after this.
    unsafe { space_arm_controller_destroy(handle) };
}
