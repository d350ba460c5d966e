//! The opaque handle and the functions that build, start, step, read, reset and destroy it.

use crate::error_buffer::write_message;
use crate::params::SpaceArmPtppcParams;
use crate::{
    SPACE_ARM_CALL_FAILED, SPACE_ARM_CALL_NULL_ARGUMENT, SPACE_ARM_CALL_PANICKED, SPACE_ARM_CALL_WRONG_LENGTH,
    SPACE_ARM_MAX_JOINTS, SpaceArmResult,
};
use controller::dynamic::{self, DynLaw, StartError};
use std::ffi::{CStr, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// A controller: one law of a fixed joint count. Opaque to C; one thread at a time.
pub struct SpaceArmController {
    law: Box<dyn DynLaw>,
    /// Set when the law panicked: its state may be half-updated, so it refuses to step until reset.
    poisoned: bool,
}

/// The per-joint signals of the last accepted step (joints beyond `joints` are 0).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpaceArmDiagnostics {
    /// The law's joint count.
    pub joints: usize,
    /// t − t0 of the last accepted step, s.
    pub time_s: f64,
    /// Joint-angle error q̃ = q − q_r, rad.
    pub q_err_rad: [f64; SPACE_ARM_MAX_JOINTS],
    /// Auxiliary state x = ξ q̃ + (ω − q̇_r), rad/s.
    pub x: [f64; SPACE_ARM_MAX_JOINTS],
    /// TD velocity estimate ω, rad/s.
    pub velocity_estimate_rad_s: [f64; SPACE_ARM_MAX_JOINTS],
    /// q funnel half-width α_q(t), rad (+∞ for the traditional PPC, which has none).
    pub alpha_q: [f64; SPACE_ARM_MAX_JOINTS],
    /// x funnel half-width α_x(t), rad/s.
    pub alpha_x: [f64; SPACE_ARM_MAX_JOINTS],
    /// Accepted steps since start.
    pub steps: u64,
    /// Samples rejected (non-finite or out of order) since start.
    pub rejections: u64,
}

/// Runs `f`, turning a panic into [`SpaceArmResult::Panicked`].
fn guarded(f: impl FnOnce() -> SpaceArmResult) -> SpaceArmResult {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(SpaceArmResult::Panicked)
}

/// Boxes `law` into `*out`.
///
/// # Safety
/// `out` is valid for a write.
unsafe fn hand_out(law: Box<dyn DynLaw>, out: *mut *mut SpaceArmController) -> SpaceArmResult {
    let handle = Box::into_raw(Box::new(SpaceArmController { law, poisoned: false }));
    // SAFETY: `out` is non-NULL (both callers check it before calling) and valid for a write of one
    // pointer (this function's `# Safety`, from the callers' header contract: "`out` is NULL or
    // valid for a write").
    unsafe { *out = handle };
    SpaceArmResult::Ok
}

/// Builds a controller from a scenario's TOML text (its `[controller]` and `[reference]`
/// tables; 6 joints), validated with the rules and messages of the `controller` command. On
/// success `*out` holds the handle; otherwise `*out` is NULL and `error` (of `error_len` bytes,
/// may be NULL) receives the message the command would print.
///
/// Allocates: call it before the real-time loop (ros2_control's `on_configure`).
///
/// # Safety
/// `toml` is NULL or a NUL-terminated string; `out` is NULL or valid for a write; `error` is
/// NULL or valid for `error_len` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn space_arm_controller_from_toml(
    toml: *const c_char,
    out: *mut *mut SpaceArmController,
    error: *mut c_char,
    error_len: usize,
) -> SpaceArmResult {
    guarded(|| {
        if out.is_null() {
            // SAFETY: `error` is NULL or valid for `error_len` bytes of writes (the header's
            // contract for this function); `write_message` writes nothing for NULL or a zero
            // length, and never past `error_len`.
            unsafe { write_message(error, error_len, "out is NULL: pass the address of a SpaceArmController pointer") };
            return SpaceArmResult::NullArgument;
        }
        // SAFETY: `out` is non-NULL (checked above) and valid for a write of one pointer (header:
        // "`out` is NULL or valid for a write").
        unsafe { *out = std::ptr::null_mut() };
        if toml.is_null() {
            // SAFETY: `error` is NULL or valid for `error_len` bytes of writes (the header's
            // contract for this function); `write_message` writes nothing for NULL or a zero
            // length, and never past `error_len`.
            unsafe { write_message(error, error_len, "toml is NULL: pass a scenario's TOML text") };
            return SpaceArmResult::NullArgument;
        }
        // SAFETY: `toml` is non-NULL (checked above) and, by the header's contract, a
        // NUL-terminated string that stays alive and unchanged for this call; `text` does not
        // outlive the call.
        let Ok(text) = unsafe { CStr::from_ptr(toml) }.to_str() else {
            // SAFETY: `error` is NULL or valid for `error_len` bytes of writes (the header's
            // contract for this function); `write_message` writes nothing for NULL or a zero
            // length, and never past `error_len`.
            unsafe { write_message(error, error_len, "toml is not UTF-8 text") };
            return SpaceArmResult::InvalidUtf8;
        };
        match dynamic::from_toml(text) {
            // SAFETY: `out` is non-NULL (checked above) and valid for a write (header: "`out` is
            // NULL or valid for a write"), as `hand_out` requires.
            Ok(law) => unsafe { hand_out(law, out) },
            Err(e) => {
                // SAFETY: `error` is NULL or valid for `error_len` bytes of writes (the header's
                // contract for this function); `write_message` writes nothing for NULL or a zero
                // length, and never past `error_len`.
                unsafe { write_message(error, error_len, &e.to_string()) };
                SpaceArmResult::InvalidConfig
            }
        }
    })
}

/// Builds a PTPPC from a parameter struct (1 to `SPACE_ARM_MAX_JOINTS` joints), validated with
/// the same rules and messages as a scenario file's (`controller.k[2] = -1 is out of range …`).
/// Results as for [`space_arm_controller_from_toml`]. Allocates.
///
/// # Safety
/// `params` is NULL or valid for a read, and each of its non-NULL per-joint pointers is valid
/// for `params->joints` reads; `out` and `error` as for [`space_arm_controller_from_toml`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn space_arm_controller_from_params(
    params: *const SpaceArmPtppcParams,
    out: *mut *mut SpaceArmController,
    error: *mut c_char,
    error_len: usize,
) -> SpaceArmResult {
    guarded(|| {
        if out.is_null() || params.is_null() {
            let which = if out.is_null() { "out" } else { "params" };
            // SAFETY: `error` is NULL or valid for `error_len` bytes of writes (the header's
            // contract for this function); `write_message` writes nothing for NULL or a zero
            // length, and never past `error_len`.
            unsafe { write_message(error, error_len, &format!("{which} is NULL")) };
            return SpaceArmResult::NullArgument;
        }
        // SAFETY: `out` is non-NULL (checked above) and valid for a write of one pointer (header:
        // "`out` and `error` as for space_arm_controller_from_toml": NULL or valid for a write).
        unsafe { *out = std::ptr::null_mut() };
        // SAFETY: `params` is non-NULL (checked above) and valid for a read of one
        // `SpaceArmPtppcParams`, and each of its non-NULL per-joint pointers is valid for
        // `params->joints` reads (header, space_arm_controller_from_params), as `spec` requires.
        let spec = match unsafe { (*params).spec() } {
            Ok(spec) => spec,
            Err(field) => {
                // SAFETY: `error` is NULL or valid for `error_len` bytes of writes (the header's
                // contract for this function); `write_message` writes nothing for NULL or a zero
                // length, and never past `error_len`.
                unsafe {
                    write_message(error, error_len, &format!("params->{field} is NULL: give one value per joint"))
                };
                return SpaceArmResult::NullArgument;
            }
        };
        match dynamic::ptppc_from_spec(&spec) {
            // SAFETY: `out` is non-NULL (checked above) and valid for a write (header), as
            // `hand_out` requires.
            Ok(law) => unsafe { hand_out(law, out) },
            Err(e) => {
                // SAFETY: `error` is NULL or valid for `error_len` bytes of writes (the header's
                // contract for this function); `write_message` writes nothing for NULL or a zero
                // length, and never past `error_len`.
                unsafe { write_message(error, error_len, &e.to_string()) };
                SpaceArmResult::InvalidConfig
            }
        }
    })
}

/// Starts the law on its first sample `(t0, q0)` (checking the initial conditions of the
/// paper's Theorem 1), writes the first torque into `tau_out` and its status bits into
/// `*status_out` (may be NULL). `q_len` must be the law's joint count and `tau_len` at least
/// that. On `SPACE_ARM_RESULT_INITIAL_CONDITION`, `error` names the joint and the law is not
/// started: send zero torque.
///
/// # Safety
/// `controller` is NULL or a live handle; `q0` is NULL or valid for `q_len` reads; `tau_out`
/// is NULL or valid for `tau_len` writes, and does not overlap `q0`; `status_out` is NULL or
/// valid for a write; `error` is NULL or valid for `error_len` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn space_arm_controller_start(
    controller: *mut SpaceArmController,
    t0: f64,
    q0: *const f64,
    q_len: usize,
    tau_out: *mut f64,
    tau_len: usize,
    status_out: *mut u32,
    error: *mut c_char,
    error_len: usize,
) -> SpaceArmResult {
    // SAFETY: `controller` is NULL (then `as_mut` gives `None`) or a live handle from
    // `space_arm_controller_from_toml`/`_from_params` not yet destroyed, used by one thread at a
    // time (header: "`controller` is NULL or a live handle"; "one thread at a time"), so this is
    // the only reference to it during the call.
    let Some(c) = (unsafe { controller.as_mut() }) else {
        // SAFETY: `error` is NULL or valid for `error_len` bytes of writes (the header's contract
        // for this function); `write_message` writes nothing for NULL or a zero length, and never
        // past `error_len`.
        unsafe { write_message(error, error_len, "controller is NULL") };
        return SpaceArmResult::NullArgument;
    };
    if q0.is_null() || tau_out.is_null() {
        // SAFETY: `error` is NULL or valid for `error_len` bytes of writes (the header's contract
        // for this function); `write_message` writes nothing for NULL or a zero length, and never
        // past `error_len`.
        unsafe { write_message(error, error_len, if q0.is_null() { "q0 is NULL" } else { "tau_out is NULL" }) };
        return SpaceArmResult::NullArgument;
    }
    // SAFETY: `q0` and `tau_out` are non-NULL (checked above); the header's contract makes `q0`
    // valid for `q_len` reads and `tau_out` for `tau_len` writes, for this call, and the two do
    // not overlap (header: "does not overlap `q0`").
    let (q0, tau) =
        unsafe { (std::slice::from_raw_parts(q0, q_len), std::slice::from_raw_parts_mut(tau_out, tau_len)) };
    let result = catch_unwind(AssertUnwindSafe(|| c.law.start(t0, q0, tau)));
    let (code, status, message) = match result {
        Ok(Ok(status)) => {
            c.poisoned = false;
            (SpaceArmResult::Ok, status, None)
        }
        Ok(Err(StartError::Call(e))) => (SpaceArmResult::WrongLength, SPACE_ARM_CALL_FAILED, Some(e.to_string())),
        Ok(Err(StartError::InitialCondition(e))) => {
            (SpaceArmResult::InitialCondition, ipc_types::status::NOT_STARTED, Some(e.to_string()))
        }
        Err(_) => {
            c.poisoned = true;
            (SpaceArmResult::Panicked, SPACE_ARM_CALL_FAILED | SPACE_ARM_CALL_PANICKED, Some("the law panicked".into()))
        }
    };
    if code != SpaceArmResult::Ok {
        tau.fill(0.0);
    }
    if let Some(message) = message {
        // SAFETY: `error` is NULL or valid for `error_len` bytes of writes (the header's contract
        // for this function); `write_message` writes nothing for NULL or a zero length, and never
        // past `error_len`.
        unsafe { write_message(error, error_len, &message) };
    }
    if !status_out.is_null() {
        // SAFETY: `status_out` is non-NULL (checked just above) and valid for a write of one `u32`
        // (header: "`status_out` is NULL or valid for a write").
        unsafe { *status_out = status };
    }
    code
}

/// One control step on sample `(t, q)`: writes the torque into `tau_out[0..joints)` and returns
/// the status bits (`SPACE_ARM_STATUS_*` of `space_arm_ipc.h`).
///
/// When the status has a bit of `SPACE_ARM_STATUS_REJECTED_MASK` (non-finite or out-of-order
/// sample, law not started) or [`SPACE_ARM_CALL_FAILED`] (NULL argument, wrong `q_len`, short
/// `tau_len`, a caught panic), the torque is the safe output, zero, and the caller decides what
/// its actuators do. Real-time safe: no allocation, no lock, no system call.
///
/// # Safety
/// `controller` is NULL or a live handle used by one thread at a time; `q` is NULL or valid for
/// `q_len` reads; `tau_out` is NULL or valid for `tau_len` writes, and does not overlap `q`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn space_arm_controller_step(
    controller: *mut SpaceArmController,
    t: f64,
    q: *const f64,
    q_len: usize,
    tau_out: *mut f64,
    tau_len: usize,
) -> u32 {
    let tau: &mut [f64] = if tau_out.is_null() {
        &mut []
    } else {
        // SAFETY: `tau_out` is non-NULL (this branch) and valid for `tau_len` writes (header:
        // "`tau_out` is NULL or valid for `tau_len` writes").
        unsafe { std::slice::from_raw_parts_mut(tau_out, tau_len) }
    };
    // SAFETY: `controller` is NULL (then `as_mut` gives `None` and the call is refused) or a live
    // handle not yet destroyed, used by one thread at a time (header: "a live handle used by one
    // thread at a time"), so this is the only reference to it during the call.
    let (Some(c), false, false) = (unsafe { controller.as_mut() }, q.is_null(), tau_out.is_null()) else {
        tau.fill(0.0);
        return SPACE_ARM_CALL_FAILED | SPACE_ARM_CALL_NULL_ARGUMENT;
    };
    if c.poisoned {
        tau.fill(0.0);
        return SPACE_ARM_CALL_FAILED | SPACE_ARM_CALL_PANICKED;
    }
    // SAFETY: `q` is non-NULL (checked above) and valid for `q_len` reads (header: "`q` is NULL or
    // valid for `q_len` reads"), and it does not overlap `tau_out` (header: "does not overlap `q`").
    let q = unsafe { std::slice::from_raw_parts(q, q_len) };
    match catch_unwind(AssertUnwindSafe(|| c.law.step(t, q, tau))) {
        Ok(Ok(status)) => status,
        Ok(Err(_)) => {
            tau.fill(0.0);
            SPACE_ARM_CALL_FAILED | SPACE_ARM_CALL_WRONG_LENGTH
        }
        Err(_) => {
            c.poisoned = true;
            tau.fill(0.0);
            SPACE_ARM_CALL_FAILED | SPACE_ARM_CALL_PANICKED
        }
    }
}

/// Copies the last accepted step's signals into `*out`.
///
/// # Safety
/// `controller` is NULL or a live handle; `out` is NULL or valid for a write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn space_arm_controller_diagnostics(
    controller: *const SpaceArmController,
    out: *mut SpaceArmDiagnostics,
) -> SpaceArmResult {
    // SAFETY: `controller` is NULL or a live, not yet destroyed handle, and `out` is NULL or valid
    // for a write of one `SpaceArmDiagnostics` (header: "`controller` is NULL or a live handle;
    // `out` is NULL or valid for a write"); `as_ref`/`as_mut` give `None` for NULL. The handle is
    // only read, and `out` is the caller's own struct, not part of it.
    let (Some(c), Some(out)) = (unsafe { controller.as_ref() }, unsafe { out.as_mut() }) else {
        return SpaceArmResult::NullArgument;
    };
    guarded(|| {
        let d = c.law.diagnostics();
        let n = c.law.joints();
        let fill = |values: &[f64]| {
            let mut a = [0.0; SPACE_ARM_MAX_JOINTS];
            a[..n].copy_from_slice(values);
            a
        };
        let (steps, rejections) = c.law.steps_and_rejections();
        *out = SpaceArmDiagnostics {
            joints: n,
            time_s: d.time_s,
            q_err_rad: fill(d.q_err_rad),
            x: fill(d.x),
            velocity_estimate_rad_s: fill(d.velocity_estimate_rad_s),
            alpha_q: fill(d.alpha_q),
            alpha_x: fill(d.alpha_x),
            steps,
            rejections,
        };
        SpaceArmResult::Ok
    })
}

/// The law's joint count (0 for NULL).
///
/// # Safety
/// `controller` is NULL or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn space_arm_controller_joints(controller: *const SpaceArmController) -> usize {
    // SAFETY: `controller` is NULL (`as_ref` gives `None`, answered 0) or a live handle not yet
    // destroyed (header: "`controller` is NULL or a live handle"); it is only read.
    unsafe { controller.as_ref() }.map_or(0, |c| c.law.joints())
}

/// Returns the law to its state before `start` (and clears a caught panic); start it again with
/// the next sample.
///
/// # Safety
/// `controller` is NULL or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn space_arm_controller_reset(controller: *mut SpaceArmController) -> SpaceArmResult {
    // SAFETY: `controller` is NULL (`as_mut` gives `None`, refused) or a live handle not yet
    // destroyed, used by one thread at a time (header), so this is the only reference to it.
    let Some(c) = (unsafe { controller.as_mut() }) else { return SpaceArmResult::NullArgument };
    let result = guarded(|| {
        c.law.reset();
        SpaceArmResult::Ok
    });
    c.poisoned = result != SpaceArmResult::Ok;
    result
}

/// Frees the handle (NULL is ignored). The handle must not be used afterwards.
///
/// # Safety
/// `controller` is NULL or a live handle from one of the `from_*` functions, destroyed once.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn space_arm_controller_destroy(controller: *mut SpaceArmController) {
    if !controller.is_null() {
        // SAFETY: `controller` is non-NULL (checked above) and, by the header's contract, a live
        // handle from one of the `from_*` functions (made by `hand_out` with `Box::into_raw`),
        // destroyed once: nothing uses it after this call, so the box is reclaimed exactly once.
        drop(unsafe { Box::from_raw(controller) });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use controller::dynamic::{CallError, DynDiagnostics};

    /// A law that panics on its second step: a stand-in for a bug.
    struct PanicsOnSecondStep(u32);

    impl DynLaw for PanicsOnSecondStep {
        fn joints(&self) -> usize {
            1
        }
        fn name(&self) -> &'static str {
            "panics"
        }
        fn start(&mut self, _: f64, _: &[f64], tau: &mut [f64]) -> Result<u32, StartError> {
            tau[0] = 1.0;
            Ok(0)
        }
        fn step(&mut self, _: f64, _: &[f64], tau: &mut [f64]) -> Result<u32, CallError> {
            self.0 += 1;
            assert!(self.0 < 2, "a bug in the law");
            tau[0] = 1.0;
            Ok(0)
        }
        fn diagnostics(&self) -> DynDiagnostics<'_> {
            DynDiagnostics {
                time_s: 0.0,
                q_err_rad: &[0.0],
                x: &[0.0],
                velocity_estimate_rad_s: &[0.0],
                alpha_q: &[0.0],
                alpha_x: &[0.0],
            }
        }
        fn steps_and_rejections(&self) -> (u64, u64) {
            (u64::from(self.0), 0)
        }
        fn reset(&mut self) {
            self.0 = 0;
        }
    }

    #[test]
    fn a_panic_in_the_law_becomes_a_status_and_the_handle_refuses_to_step_until_reset() {
        let mut c = SpaceArmController { law: Box::new(PanicsOnSecondStep(0)), poisoned: false };
        let (q, mut tau) = ([0.0], [0.0]);
        // SAFETY: `c` is a live handle this test owns (one thread), and `q` and `tau` are two
        // distinct buffers of one double each, the lengths passed.
        let step = |c: &mut SpaceArmController, tau: &mut [f64; 1]| unsafe {
            space_arm_controller_step(c, 0.0, q.as_ptr(), 1, tau.as_mut_ptr(), 1)
        };
        assert_eq!(step(&mut c, &mut tau), 0);
        assert_eq!(tau, [1.0]);
        assert_eq!(step(&mut c, &mut tau), SPACE_ARM_CALL_FAILED | SPACE_ARM_CALL_PANICKED);
        assert_eq!(tau, [0.0], "the safe output");
        assert_eq!(step(&mut c, &mut tau), SPACE_ARM_CALL_FAILED | SPACE_ARM_CALL_PANICKED, "poisoned");
        // SAFETY: `c` is a live handle this test owns, used by this thread only.
        assert_eq!(unsafe { space_arm_controller_reset(&mut c) }, SpaceArmResult::Ok);
        assert_eq!(step(&mut c, &mut tau), 0, "usable again after reset");
    }
}
