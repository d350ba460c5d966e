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

use nalgebra::{Quaternion, UnitQuaternion};

use crate::math::kernel::{SV, V3, joint_array, joint_vector};
use crate::state::{GeneralizedAcceleration, GeneralizedForce, State};

/// What the dynamics return for one stage: the accelerations and the generalized force that was
/// applied (kept so the step can report the force it integrated).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StageEvaluation<const N: usize> {
    /// Base spatial acceleration (base coordinates) and joint accelerations.
    pub acceleration: GeneralizedAcceleration<N>,
    /// The generalized force applied at this stage (base wrench in base coordinates, joint torques).
    pub applied: GeneralizedForce<N>,
}

/// The state in the embedding the integrator works in (orientation as an unnormalised quaternion
/// `[w, x, y, z]`), as plain arrays so the step costs little in unoptimised builds too.
#[derive(Debug, Clone, Copy)]
struct Embedded<const N: usize> {
    p: [f64; 3],
    quat: [f64; 4],
    nu: [f64; 6],
    q: [f64; N],
    qd: [f64; N],
}

/// `x + h k`, component-wise.
#[inline(always)]
fn axpy<const L: usize>(x: &[f64; L], k: &[f64; L], h: f64) -> [f64; L] {
    let mut out = *x;
    for (o, d) in out.iter_mut().zip(k) {
        *o += h * d;
    }
    out
}

/// `x + s (k1 + 2 k2 + 2 k3 + k4)`, component-wise.
#[inline(always)]
fn rk4_sum<const L: usize>(x: &[f64; L], k: [&[f64; L]; 4], s: f64) -> [f64; L] {
    let mut out = *x;
    for i in 0..L {
        out[i] += s * (k[0][i] + 2.0 * (k[1][i] + k[2][i]) + k[3][i]);
    }
    out
}

impl<const N: usize> Embedded<N> {
    fn from_state(s: &State<N>) -> Self {
        let q = s.base_orientation;
        Self {
            p: V3::from_na(&s.base_position).0,
            quat: [q.w, q.i, q.j, q.k],
            nu: s.base_velocity.data.0[0],
            q: joint_array(&s.q),
            qd: joint_array(&s.qd),
        }
    }

    /// The state this point stands for (orientation normalised).
    fn to_state(self) -> State<N> {
        let [w, x, y, z] = self.quat;
        State {
            base_position: V3(self.p).to_na(),
            base_orientation: UnitQuaternion::new_normalize(Quaternion::new(w, x, y, z)),
            base_velocity: SV {
                ang: V3([self.nu[0], self.nu[1], self.nu[2]]),
                lin: V3([self.nu[3], self.nu[4], self.nu[5]]),
            }
            .to_na(),
            q: joint_vector(self.q),
            qd: joint_vector(self.qd),
        }
    }

    /// `self + h k`.
    fn advanced(&self, k: &Embedded<N>, h: f64) -> Self {
        Self {
            p: axpy(&self.p, &k.p, h),
            quat: axpy(&self.quat, &k.quat, h),
            nu: axpy(&self.nu, &k.nu, h),
            q: axpy(&self.q, &k.q, h),
            qd: axpy(&self.qd, &k.qd, h),
        }
    }
}

/// Time derivative at `x`, whose normalised form is `state`, given the dynamics' evaluation there.
fn derivative<const N: usize>(x: &Embedded<N>, state: &State<N>, eval: &StageEvaluation<N>) -> Embedded<N> {
    let [w, qx, qy, qz] = x.quat;
    let omega = V3([x.nu[0], x.nu[1], x.nu[2]]);
    let u = V3([qx, qy, qz]);
    // Q̇ = ½ Q ⊗ (0, ω) = ½ (−u·ω, w ω + u × ω)
    let vec = omega * w + u.cross(&omega);
    let quat_dot = [-0.5 * u.dot(&omega), 0.5 * vec.0[0], 0.5 * vec.0[1], 0.5 * vec.0[2]];
    // ṗ = R v with R from the normalised quaternion: v + 2 ŵ (û × v) + 2 û × (û × v).
    let q = state.base_orientation;
    let (wn, un) = (q.w, V3([q.i, q.j, q.k]));
    let v = V3([x.nu[3], x.nu[4], x.nu[5]]);
    let t = un.cross(&v) * 2.0;
    let p_dot = v + t * wn + un.cross(&t);
    Embedded {
        p: p_dot.0,
        quat: quat_dot,
        nu: eval.acceleration.base.data.0[0],
        q: x.qd,
        qd: joint_array(&eval.acceleration.joints),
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
        p: rk4_sum(&x0.p, [&k1.p, &k2.p, &k3.p, &k4.p], sixth),
        quat: rk4_sum(&x0.quat, [&k1.quat, &k2.quat, &k3.quat, &k4.quat], sixth),
        nu: rk4_sum(&x0.nu, [&k1.nu, &k2.nu, &k3.nu, &k4.nu], sixth),
        q: rk4_sum(&x0.q, [&k1.q, &k2.q, &k3.q, &k4.q], sixth),
        qd: rk4_sum(&x0.qd, [&k1.qd, &k2.qd, &k3.qd, &k4.qd], sixth),
    };
    let base = |e: &StageEvaluation<N>| e.applied.base.data.0[0];
    let joints = |e: &StageEvaluation<N>| joint_array(&e.applied.joints);
    let mean = GeneralizedForce {
        base: nalgebra::Vector6::from(rk4_sum(&[0.0; 6], [&base(&e1), &base(&e2), &base(&e3), &base(&e4)], 1.0 / 6.0)),
        joints: joint_vector(rk4_sum(&[0.0; N], [&joints(&e1), &joints(&e2), &joints(&e3), &joints(&e4)], 1.0 / 6.0)),
    };
    (x_next.to_state(), mean)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{JointVector, Vector3, Vector6};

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
