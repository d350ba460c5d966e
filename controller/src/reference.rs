//! Joint-angle references q_r(t) and their velocities q̇_r(t).

use crate::validation::{ConfigError, finite_each};
use ipc_types::JOINT_COUNT;

/// A reference trajectory for `N` joints (default 6); t is the scenario's simulated time, seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reference<const N: usize = JOINT_COUNT> {
    /// Constant set-point q_r (rad), q̇_r = 0 (scenarios S1–S3, S5).
    SetPoint {
        /// Target joint angles, rad.
        q_rad: [f64; N],
    },
    /// Per joint q_r = A sin(ω t + φ) + c, q̇_r = A ω cos(ω t + φ) (eq. 51, scenario S4).
    Sinusoid {
        /// Amplitude A, rad.
        amplitude_rad: [f64; N],
        /// Angular frequency ω, rad/s.
        angular_frequency_rad_s: [f64; N],
        /// Phase φ, rad.
        phase_rad: [f64; N],
        /// Offset c, rad.
        offset_rad: [f64; N],
    },
}

impl Reference<JOINT_COUNT> {
    /// Eq. (51) as printed: q_r1 = −q_r2 = 0.436 sin(0.025π t + 0.5π) + 0.436, likewise 0.262
    /// for joints 3–4 and 0.175 for joints 5–6.
    pub fn paper_eq51() -> Self {
        let a = [0.436, -0.436, 0.262, -0.262, 0.175, -0.175];
        Self::Sinusoid {
            amplitude_rad: a,
            angular_frequency_rad_s: [0.025 * std::f64::consts::PI; JOINT_COUNT],
            phase_rad: [0.5 * std::f64::consts::PI; JOINT_COUNT],
            offset_rad: a,
        }
    }
}

impl<const N: usize> Reference<N> {
    /// Checks that every number is finite; the error names the scenario-file key
    /// (`reference.q_rad[i]`, `reference.amplitude_rad[i]`, …, joint index 1-based).
    pub fn validate(&self) -> Result<(), ConfigError> {
        match self {
            Self::SetPoint { q_rad } => finite_each("reference.q_rad", q_rad),
            Self::Sinusoid { amplitude_rad, angular_frequency_rad_s, phase_rad, offset_rad } => {
                finite_each("reference.amplitude_rad", amplitude_rad)?;
                finite_each("reference.angular_frequency_rad_s", angular_frequency_rad_s)?;
                finite_each("reference.phase_rad", phase_rad)?;
                finite_each("reference.offset_rad", offset_rad)
            }
        }
    }

    /// (q_r(t), q̇_r(t)) in rad and rad/s. Real-time safe: no allocation.
    #[inline]
    pub fn at(&self, t: f64) -> ([f64; N], [f64; N]) {
        match self {
            Self::SetPoint { q_rad } => (*q_rad, [0.0; N]),
            Self::Sinusoid { amplitude_rad, angular_frequency_rad_s, phase_rad, offset_rad } => {
                let mut q = [0.0; N];
                let mut qd = [0.0; N];
                for i in 0..N {
                    let (s, c) = (angular_frequency_rad_s[i] * t + phase_rad[i]).sin_cos();
                    q[i] = amplitude_rad[i] * s + offset_rad[i];
                    qd[i] = amplitude_rad[i] * angular_frequency_rad_s[i] * c;
                }
                (q, qd)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq51_starts_at_twice_its_amplitude_at_rest_and_its_velocity_is_the_derivative() {
        let r = Reference::paper_eq51();
        let (q0, qd0) = r.at(0.0);
        let expected = [0.872, -0.872, 0.524, -0.524, 0.35, -0.35];
        for i in 0..JOINT_COUNT {
            assert!((q0[i] - expected[i]).abs() < 1e-12);
            assert!(qd0[i].abs() < 1e-12);
        }
        for t in [3.0, 17.5, 39.0] {
            let h = 1e-5;
            let (qp, _) = r.at(t + h);
            let (qm, _) = r.at(t - h);
            let (_, qd) = r.at(t);
            for i in 0..JOINT_COUNT {
                assert!(((qp[i] - qm[i]) / (2.0 * h) - qd[i]).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn a_set_point_has_zero_velocity() {
        let r = Reference::SetPoint { q_rad: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6] };
        assert_eq!(r.at(12.0), ([0.1, 0.2, 0.3, 0.4, 0.5, 0.6], [0.0; 6]));
    }

    #[test]
    fn a_non_finite_reference_is_refused_naming_the_key_and_joint() {
        let r = Reference::SetPoint { q_rad: [0.0, f64::NAN, 0.0] };
        assert_eq!(
            r.validate().unwrap_err().to_string(),
            "reference.q_rad[2] = NaN is out of range: allowed a finite number"
        );
        let mut s = Reference::paper_eq51();
        if let Reference::Sinusoid { phase_rad, .. } = &mut s {
            phase_rad[5] = f64::INFINITY;
        }
        assert!(s.validate().unwrap_err().to_string().starts_with("reference.phase_rad[6] = inf"));
        assert_eq!(Reference::paper_eq51().validate(), Ok(()));
    }
}
