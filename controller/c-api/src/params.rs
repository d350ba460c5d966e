//! The plain parameter struct a C caller fills to build a PTPPC without a scenario file.

use controller::TdGains;
use controller::dynamic::{MAX_JOINTS, PtppcSpec};

/// Gains of the hyperbolic-sine tracking differentiator (the same for every joint).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpaceArmTdGains {
    /// p0, 1/s: overall bandwidth.
    pub p0: f64,
    /// p1: position-error gain.
    pub p1: f64,
    /// p2: velocity damping gain.
    pub p2: f64,
    /// s1, 1/rad: position-error sinh scale.
    pub s1: f64,
    /// s2: velocity sinh scale.
    pub s2: f64,
}

/// PTPPC parameters, as the `[controller]` table of a scenario file names them. Every pointer
/// points at `joints` doubles (1 to `SPACE_ARM_MAX_JOINTS`); the reference is a set-point.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct SpaceArmPtppcParams {
    /// Joint count.
    pub joints: usize,
    /// δ ∈ (0, 1): the narrow side of each funnel is δ·α.
    pub delta: f64,
    /// γ ∈ (0, 1) of the prescribed-time decay.
    pub gamma: f64,
    /// ξ > 0, 1/s.
    pub xi: f64,
    /// Prescribed settling time T > 0, s.
    pub settling_time_s: f64,
    /// Gain k per joint (> 0).
    pub k: *const f64,
    /// |τ| limit per joint, N m (> 0).
    pub torque_limit_nm: *const f64,
    /// α⁰_q per joint, rad.
    pub funnel_q_initial: *const f64,
    /// α^T_q per joint, rad (0 < α^T_q < α⁰_q).
    pub funnel_q_steady: *const f64,
    /// α⁰_x per joint, rad/s.
    pub funnel_x_initial: *const f64,
    /// α^T_x per joint, rad/s (0 < α^T_x < α⁰_x).
    pub funnel_x_steady: *const f64,
    /// Differentiator gains ([`space_arm_td_gains_paper`] gives the paper's).
    pub td_gains: SpaceArmTdGains,
    /// Differentiator sub-steps per sample (1 to 1000).
    pub td_substeps: u32,
    /// Set-point q_r per joint, rad.
    pub reference_q_rad: *const f64,
}

/// The paper's differentiator gains: p0 = p1 = p2 = 18, s1 = s2 = 9.
#[unsafe(no_mangle)]
pub extern "C" fn space_arm_td_gains_paper() -> SpaceArmTdGains {
    let g = TdGains::PAPER;
    SpaceArmTdGains { p0: g.p0, p1: g.p1, p2: g.p2, s1: g.s1, s2: g.s2 }
}

impl SpaceArmPtppcParams {
    /// The run-time spec these parameters describe; `Err(field)` names a NULL per-joint pointer.
    ///
    /// # Safety
    /// Every non-NULL pointer is valid for `joints` reads (checked against the joint limit
    /// first, so no read runs past a buffer the caller sized for `joints`).
    pub(crate) unsafe fn spec(&self) -> Result<PtppcSpec<'_>, &'static str> {
        let joints = self.joints;
        // A joint count out of range reads nothing: the builder then refuses it by name.
        let readable = if (1..=MAX_JOINTS).contains(&joints) { joints } else { 0 };
        let slice = |ptr: *const f64, field: &'static str| -> Result<&[f64], &'static str> {
            if readable == 0 {
                return Ok(&[]);
            }
            if ptr.is_null() {
                return Err(field);
            }
            // SAFETY: the caller guarantees `joints` readable doubles at a non-NULL pointer.
            Ok(unsafe { std::slice::from_raw_parts(ptr, readable) })
        };
        let g = self.td_gains;
        Ok(PtppcSpec {
            joints,
            delta: self.delta,
            gamma: self.gamma,
            xi: self.xi,
            settling_time_s: self.settling_time_s,
            k: slice(self.k, "k")?,
            torque_limit_nm: slice(self.torque_limit_nm, "torque_limit_nm")?,
            funnel_q_initial: slice(self.funnel_q_initial, "funnel_q_initial")?,
            funnel_q_steady: slice(self.funnel_q_steady, "funnel_q_steady")?,
            funnel_x_initial: slice(self.funnel_x_initial, "funnel_x_initial")?,
            funnel_x_steady: slice(self.funnel_x_steady, "funnel_x_steady")?,
            td_gains: TdGains { p0: g.p0, p1: g.p1, p2: g.p2, s1: g.s1, s2: g.s2 },
            td_substeps: self.td_substeps,
            reference_q_rad: slice(self.reference_q_rad, "reference_q_rad")?,
        })
    }
}
