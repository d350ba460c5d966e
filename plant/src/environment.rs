//! What acts on the arm besides the controller: the base's attitude control and the disturbance.

use crate::math::{JointVector, UnitQuaternion, Vector3};

/// Base attitude PD loop holding a reference attitude (the spacecraft's attitude control system).
///
/// Law (quaternion-error PD, Wie 2008 §7.3): with `δQ = Q_ref⁻¹ ⊗ Q = (w, ε)` the rotation from the
/// base frame to the reference frame, `τ_b = −K_p · 2 sgn(w) ε − K_d ω_b` (N m, base coordinates).
/// `2 sgn(w) ε ≈ θ` (rotation-vector error, rad) for small errors, and `sgn(w)` takes the short way round.
/// Evaluated continuously (at every integrator stage), like an analogue loop.
///
/// Default gains: `K_p = 300 N m/rad`, `K_d = 190 N m s/rad`. On the 30 kg m² base alone that is
/// `ω_n = √(K_p/I) = 3.16 rad/s` (0.50 Hz) and `ζ = K_d / (2√(K_p I)) = 1.0`; with the arm's inertia
/// added (up to ≈ 100 kg m² about some axes) the loop stays well damped (`ζ` ≥ 0.55, `ω_n` ≥ 0.27 Hz).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseAttitudePd {
    /// Proportional gain (N m/rad).
    pub kp: f64,
    /// Derivative gain (N m s/rad).
    pub kd: f64,
}

impl BaseAttitudePd {
    /// Control torque on the base (N m, base coordinates) for orientation `orientation` (base-to-world),
    /// reference `reference` (base-to-world) and base angular velocity `omega` (rad/s, base coordinates).
    #[inline]
    pub fn torque(&self, reference: &UnitQuaternion, orientation: &UnitQuaternion, omega: &Vector3) -> Vector3 {
        let error = reference.inverse() * orientation;
        let sign = if error.w < 0.0 { -1.0 } else { 1.0 };
        -(error.imag() * (2.0 * sign * self.kp)) - omega * self.kd
    }
}

/// Sinusoidal disturbance on every joint and on the three rotational axes of the base.
///
/// Channel `k` (joints `k = 0..N−1`, then base x, y, z as `k = N, N+1, N+2`):
/// `d_k(t) = A sin(2π f t + φ_k)` with `φ_k = 2π k / (N + 3)`, so the channels are spread evenly in phase
/// rather than all pushing together. Defaults: `A = 0.1 N m` (the paper's peak amplitude), `f = 0.1 Hz`
/// (the paper gives no frequency; 0.1 Hz is slow against the control rate and within the closed loop's
/// band, so it is felt as a load the controller must reject, not filtered away). No force on the base's
/// translation: the paper's disturbance is a torque (N m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disturbance<const N: usize> {
    amplitude: f64,
    angular_frequency: f64,
    joint_phase: [f64; N],
    base_phase: [f64; 3],
}

impl<const N: usize> Disturbance<N> {
    /// A disturbance of peak `amplitude_nm` (N m) at `frequency_hz` (Hz) with the phases above.
    pub fn new(amplitude_nm: f64, frequency_hz: f64) -> Self {
        let channels = (N + 3) as f64;
        let phase = |k: usize| 2.0 * std::f64::consts::PI * k as f64 / channels;
        Self {
            amplitude: amplitude_nm,
            angular_frequency: 2.0 * std::f64::consts::PI * frequency_hz,
            joint_phase: std::array::from_fn(phase),
            base_phase: [phase(N), phase(N + 1), phase(N + 2)],
        }
    }

    /// Phase `φ_k` of every joint channel (rad).
    pub fn joint_phases(&self) -> [f64; N] {
        self.joint_phase
    }

    /// Phase `φ_k` of the base x, y, z channels (rad).
    pub fn base_phases(&self) -> [f64; 3] {
        self.base_phase
    }

    /// Disturbance torques at time `t` (s): on the joints (N m) and on the base (N m, base coordinates).
    #[inline]
    pub fn at(&self, t: f64) -> (JointVector<N>, Vector3) {
        let wt = self.angular_frequency * t;
        let joints = JointVector::<N>::from_fn(|k, _| self.amplitude * (wt + self.joint_phase[k]).sin());
        let base = Vector3::from_fn(|k, _| self.amplitude * (wt + self.base_phase[k]).sin());
        (joints, base)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pd_torque_opposes_a_small_rotation_with_the_proportional_gain() {
        let pd = BaseAttitudePd { kp: 300.0, kd: 190.0 };
        let reference = UnitQuaternion::identity();
        let tilted = UnitQuaternion::from_scaled_axis(Vector3::new(0.0, 1e-3, 0.0));
        let tau = pd.torque(&reference, &tilted, &Vector3::zeros());
        // 2 sin(θ/2) = θ (1 − θ²/24): 4e-8 relative at θ = 1e-3.
        assert!((tau - Vector3::new(0.0, -0.3, 0.0)).norm() < 0.3 * 1e-7);
        let damping = pd.torque(&reference, &reference, &Vector3::new(0.1, 0.0, 0.0));
        assert!((damping - Vector3::new(-19.0, 0.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn the_pd_takes_the_short_way_round_for_a_sign_flipped_quaternion() {
        let pd = BaseAttitudePd { kp: 1.0, kd: 0.0 };
        let q = UnitQuaternion::from_scaled_axis(Vector3::new(0.2, 0.0, 0.0));
        let flipped = UnitQuaternion::new_unchecked(-q.into_inner());
        let reference = UnitQuaternion::identity();
        let a = pd.torque(&reference, &q, &Vector3::zeros());
        let b = pd.torque(&reference, &flipped, &Vector3::zeros());
        assert!((a - b).norm() < 1e-15);
        assert!(a.x < 0.0);
    }

    #[test]
    fn the_disturbance_peaks_at_its_amplitude_with_evenly_spread_phases() {
        let d = Disturbance::<6>::new(0.1, 0.1);
        let mut peak: f64 = 0.0;
        for k in 0..1000 {
            let (joints, base) = d.at(k as f64 * 0.01);
            peak = peak.max(joints.amax()).max(base.amax());
        }
        assert!(peak <= 0.1 && peak > 0.0999);
        let (j0, _) = d.at(0.0);
        assert_eq!(j0[0], 0.0);
        assert!((d.base_phases()[2] - 2.0 * std::f64::consts::PI * 8.0 / 9.0).abs() < 1e-15);
    }
}
