//! What acts on the arm besides the controller: the base's attitude control and the disturbance.

use crate::math::kernel::{V3, joint_vector};
use crate::math::{JointVector, UnitQuaternion, Vector3};

/// Base attitude PD loop holding a reference attitude (the spacecraft's attitude control system).
///
/// Law (quaternion-error PD, Wie 2008 §7.3): with `δQ = Q_ref⁻¹ ⊗ Q = (w, ε)` the rotation from the
/// base frame to the reference frame, `τ_b = −K_p · 2 sgn(w) ε − K_d ω_b` (N m, base coordinates).
/// `2 sgn(w) ε ≈ θ` (rotation-vector error, rad) for small errors, and `sgn(w)` takes the short way round.
/// Evaluated continuously (at every integrator stage), like an analogue loop.
///
/// Default gains: `K_p = 300 N m/rad`, `K_d = 190 N m s/rad`. On the 30 kg m² base alone that is
/// `ω_n = √(K_p/I) = 3.16 rad/s` (0.50 Hz) and `ζ = K_d / (2√(K_p I)) = 1.0`. With the arm locked, the
/// whole system's inertia about its centre of mass is 32–142 kg m² depending on axis and pose (142 about
/// y and z with the arm stretched out at q = 0, 101–105 at the S1 set-point), so the loop the base feels
/// ranges from 0.50 Hz, ζ = 0.97 down to 0.23 Hz, ζ = 0.46: damped everywhere (ζ ≥ 0.46), and far below
/// the 1 kHz sampling.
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
        self.torque_kernel(reference, orientation, &V3::from_na(omega)).to_na()
    }

    /// [`BaseAttitudePd::torque`] on kernel types (the integrator's stage path).
    #[inline]
    pub(crate) fn torque_kernel(&self, reference: &UnitQuaternion, orientation: &UnitQuaternion, omega: &V3) -> V3 {
        // δQ = Q_ref* ⊗ Q: w = w₁w₂ + v₁·v₂, ε = w₁v₂ − w₂v₁ − v₁ × v₂.
        let (w1, v1) = (reference.w, V3([reference.i, reference.j, reference.k]));
        let (w2, v2) = (orientation.w, V3([orientation.i, orientation.j, orientation.k]));
        let w = w1 * w2 + v1.dot(&v2);
        let eps = v2 * w1 - v1 * w2 - v1.cross(&v2);
        let sign = if w < 0.0 { -1.0 } else { 1.0 };
        -(eps * (2.0 * sign * self.kp)) - *omega * self.kd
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
        let (joints, base) = self.at_kernel(t);
        (joint_vector(joints), base.to_na())
    }

    /// [`Disturbance::at`] on kernel types (the integrator's stage path).
    #[inline]
    pub(crate) fn at_kernel(&self, t: f64) -> ([f64; N], V3) {
        let wt = self.angular_frequency * t;
        let mut joints = [0.0; N];
        for (d, phase) in joints.iter_mut().zip(&self.joint_phase) {
            *d = self.amplitude * (wt + phase).sin();
        }
        let [bx, by, bz] = self.base_phase;
        let a = self.amplitude;
        (joints, V3([a * (wt + bx).sin(), a * (wt + by).sin(), a * (wt + bz).sin()]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SPACE_ARM_JOINTS;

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
        let d = Disturbance::<SPACE_ARM_JOINTS>::new(0.1, 0.1);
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
