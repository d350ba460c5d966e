//! Classical 4th-order Runge–Kutta step for the base-plus-arm state.
//!
//! The state is integrated in an embedding: base position (world, m), base orientation as a 4-vector
//! quaternion, base twist (base coordinates), joint angles and rates. Kinematics:
//! `ṗ = R(Q) v`, `Q̇ = ½ Q ⊗ (0, ω)`, `ν̇ = a_base`, `q̇ = q̇`, `q̈ = q̈`.
//!
//! **Orientation.** Within a step the quaternion stages are *not* normalised: the quaternion ODE is
//! linear in `Q`, its exact flow keeps `|Q|` = 1, and wherever a rotation is needed the stage
//! quaternion is normalised first, so the embedded ODE is smooth and RK4 keeps its 4th order. At the end
//! of each step the quaternion is renormalised (a projection that moves it by O(h⁵)). This is simpler
//! than a Lie-group (Munthe-Kaas) RK4 and as accurate at the step sizes used here.

use crate::math::{JointVector, Vector3, Vector6, angular, linear};
use crate::state::{GeneralizedAcceleration, GeneralizedForce, State};
use nalgebra::{Quaternion, UnitQuaternion};

/// What the dynamics return for one stage: the accelerations and the generalized force that was
/// applied (kept so the step can report the force it integrated).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StageEvaluation<const N: usize> {
    /// Base spatial acceleration (base coordinates) and joint accelerations.
    pub acceleration: GeneralizedAcceleration<N>,
    /// The generalized force applied at this stage (base wrench in base coordinates, joint torques).
    pub applied: GeneralizedForce<N>,
}

/// The state in the embedding the integrator works in (orientation as an unnormalised quaternion).
#[derive(Debug, Clone, Copy)]
struct Embedded<const N: usize> {
    p: Vector3,
    quat: Quaternion<f64>,
    nu: Vector6,
    q: JointVector<N>,
    qd: JointVector<N>,
}

/// Time derivative of [`Embedded`].
#[derive(Debug, Clone, Copy)]
struct Derivative<const N: usize> {
    p: Vector3,
    quat: Quaternion<f64>,
    nu: Vector6,
    q: JointVector<N>,
    qd: JointVector<N>,
}

impl<const N: usize> Embedded<N> {
    fn from_state(s: &State<N>) -> Self {
        Self { p: s.base_position, quat: *s.base_orientation.quaternion(), nu: s.base_velocity, q: s.q, qd: s.qd }
    }

    /// The state this point stands for (orientation normalised).
    fn to_state(self) -> State<N> {
        State {
            base_position: self.p,
            base_orientation: UnitQuaternion::new_normalize(self.quat),
            base_velocity: self.nu,
            q: self.q,
            qd: self.qd,
        }
    }

    /// `self + h k`.
    fn advanced(&self, k: &Derivative<N>, h: f64) -> Self {
        Self {
            p: self.p + k.p * h,
            quat: self.quat + k.quat * h,
            nu: self.nu + k.nu * h,
            q: self.q + k.q * h,
            qd: self.qd + k.qd * h,
        }
    }
}

fn derivative<const N: usize>(x: &Embedded<N>, state: &State<N>, eval: &StageEvaluation<N>) -> Derivative<N> {
    let omega = angular(&x.nu);
    Derivative {
        p: state.base_orientation.transform_vector(&linear(&x.nu)),
        quat: x.quat * Quaternion::from_imag(omega) * 0.5,
        nu: eval.acceleration.base,
        q: x.qd,
        qd: eval.acceleration.joints,
    }
}

/// One RK4 step of length `h` (s) from `state` at time `t` (s).
///
/// `dynamics(t, state)` is called four times, at `t`, `t + h/2` (twice) and `t + h`, with the stage
/// states. Returns the new state and the RK4-weighted mean `(F₁ + 2F₂ + 2F₃ + F₄)/6` of the applied
/// generalized force: the quadrature of `(1/h)∫F dt` the step actually integrated.
///
/// Real-time: no allocation; cost is four calls of `dynamics`.
pub fn rk4_step<const N: usize, F>(state: &State<N>, t: f64, h: f64, mut dynamics: F) -> (State<N>, GeneralizedForce<N>)
where
    F: FnMut(f64, &State<N>) -> StageEvaluation<N>,
{
    let x0 = Embedded::from_state(state);
    let e1 = dynamics(t, state);
    let k1 = derivative(&x0, state, &e1);

    let x2 = x0.advanced(&k1, 0.5 * h);
    let s2 = x2.to_state();
    let e2 = dynamics(t + 0.5 * h, &s2);
    let k2 = derivative(&x2, &s2, &e2);

    let x3 = x0.advanced(&k2, 0.5 * h);
    let s3 = x3.to_state();
    let e3 = dynamics(t + 0.5 * h, &s3);
    let k3 = derivative(&x3, &s3, &e3);

    let x4 = x0.advanced(&k3, h);
    let s4 = x4.to_state();
    let e4 = dynamics(t + h, &s4);
    let k4 = derivative(&x4, &s4, &e4);

    let sixth = h / 6.0;
    let x_next = Embedded {
        p: x0.p + (k1.p + (k2.p + k3.p) * 2.0 + k4.p) * sixth,
        quat: x0.quat + (k1.quat + (k2.quat + k3.quat) * 2.0 + k4.quat) * sixth,
        nu: x0.nu + (k1.nu + (k2.nu + k3.nu) * 2.0 + k4.nu) * sixth,
        q: x0.q + (k1.q + (k2.q + k3.q) * 2.0 + k4.q) * sixth,
        qd: x0.qd + (k1.qd + (k2.qd + k3.qd) * 2.0 + k4.qd) * sixth,
    };
    let mean = GeneralizedForce {
        base: (e1.applied.base + (e2.applied.base + e3.applied.base) * 2.0 + e4.applied.base) / 6.0,
        joints: (e1.applied.joints + (e2.applied.joints + e3.applied.joints) * 2.0 + e4.applied.joints) / 6.0,
    };
    (x_next.to_state(), mean)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A free rigid body spinning about a fixed axis at constant rate: the orientation after time T must
    /// be the rotation by ω T, and the quaternion must stay unit.
    #[test]
    fn a_constant_spin_integrates_to_the_exact_rotation() {
        let omega = Vector3::new(0.3, -0.2, 0.5);
        let mut state =
            State::<0> { base_velocity: Vector6::new(omega.x, omega.y, omega.z, 0.0, 0.0, 0.0), ..State::default() };
        let h = 1e-2;
        let steps = 1000;
        for k in 0..steps {
            let (next, _) = rk4_step(&state, k as f64 * h, h, |_, _| StageEvaluation {
                acceleration: GeneralizedAcceleration::zeros(),
                applied: GeneralizedForce::zeros(),
            });
            state = next;
        }
        let exact = UnitQuaternion::from_scaled_axis(omega * (h * steps as f64));
        assert!(state.base_orientation.angle_to(&exact) < 1e-10);
        assert!((state.base_orientation.quaternion().norm() - 1.0).abs() < 1e-15);
    }

    /// x'' = −x (harmonic oscillator in one joint): RK4's global error at h = 0.01 over one period is
    /// ~1e-9; a first-order mistake in the stages would be ~1e-3.
    #[test]
    fn rk4_is_fourth_order_on_a_harmonic_oscillator() {
        let mut state = State::<1> { q: JointVector::<1>::new(1.0), ..State::default() };
        let h = 0.01;
        let period = 2.0 * std::f64::consts::PI;
        let steps = (period / h).round() as usize;
        let h = period / steps as f64;
        for k in 0..steps {
            let (next, _) = rk4_step(&state, k as f64 * h, h, |_, s| StageEvaluation {
                acceleration: GeneralizedAcceleration { base: Vector6::zeros(), joints: -s.q },
                applied: GeneralizedForce::zeros(),
            });
            state = next;
        }
        assert!((state.q[0] - 1.0).abs() < 1e-8);
        assert!(state.qd[0].abs() < 1e-8);
    }
}
