//! The state of the base-plus-arm system and the generalized vectors the dynamics work with.
//!
//! Generalized coordinates: base pose (position in world, unit quaternion base-to-world) and `N` joint
//! angles. Generalized velocity (6 + N): the base's spatial velocity `[ω; v]` expressed in the base frame
//! (the body twist: ω in rad/s, v = velocity of the base frame origin in m/s, both in base axes), then
//! the joint rates. Generalized forces and accelerations are ordered the same way.

use crate::math::{JointVector, Matrix3, UnitQuaternion, Vector3, Vector6, angular, linear};

/// Position and velocity of the whole system.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State<const N: usize> {
    /// Base frame origin in world coordinates (m).
    pub base_position: Vector3,
    /// Base orientation: rotation from base to world coordinates (unit quaternion).
    pub base_orientation: UnitQuaternion,
    /// Base spatial velocity `[ω; v]` in base coordinates (rad/s, m/s).
    pub base_velocity: Vector6,
    /// Joint angles (rad).
    pub q: JointVector<N>,
    /// Joint rates (rad/s).
    pub qd: JointVector<N>,
}

impl<const N: usize> Default for State<N> {
    /// At rest at the world origin, base axes aligned with world axes, all joints at 0.
    fn default() -> Self {
        Self {
            base_position: Vector3::zeros(),
            base_orientation: UnitQuaternion::identity(),
            base_velocity: Vector6::zeros(),
            q: JointVector::zeros(),
            qd: JointVector::zeros(),
        }
    }
}

impl<const N: usize> State<N> {
    /// Base rotation matrix `ʷR_b` (base to world).
    pub fn base_rotation(&self) -> Matrix3 {
        *self.base_orientation.to_rotation_matrix().matrix()
    }

    /// Base angular velocity in base coordinates (rad/s).
    pub fn base_angular_velocity(&self) -> Vector3 {
        angular(&self.base_velocity)
    }

    /// Base linear velocity (of the base frame origin) in base coordinates (m/s).
    pub fn base_linear_velocity(&self) -> Vector3 {
        linear(&self.base_velocity)
    }

    /// Whether every number of the state is finite.
    pub fn is_finite(&self) -> bool {
        self.base_position.iter().all(|v| v.is_finite())
            && self.base_orientation.coords.iter().all(|v| v.is_finite())
            && self.base_velocity.iter().all(|v| v.is_finite())
            && self.q.iter().all(|v| v.is_finite())
            && self.qd.iter().all(|v| v.is_finite())
    }
}

/// A generalized force: a wrench on the base and a torque per joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeneralizedForce<const N: usize> {
    /// Wrench on the base `[n; f]` in base coordinates, moment about the base frame origin (N m, N).
    pub base: Vector6,
    /// Joint torques (N m), positive in the direction of the joint axis.
    pub joints: JointVector<N>,
}

impl<const N: usize> GeneralizedForce<N> {
    /// All zero.
    pub fn zeros() -> Self {
        Self { base: Vector6::zeros(), joints: JointVector::zeros() }
    }

    /// Torques on the joints only.
    pub fn from_joint_torques(torques: &[f64; N]) -> Self {
        Self { base: Vector6::zeros(), joints: JointVector::from_column_slice(torques) }
    }

    /// Largest absolute component.
    pub fn max_abs(&self) -> f64 {
        self.base.amax().max(self.joints.amax())
    }
}

impl<const N: usize> std::ops::Sub for GeneralizedForce<N> {
    type Output = Self;
    fn sub(self, rhs: Self) -> Self {
        Self { base: self.base - rhs.base, joints: self.joints - rhs.joints }
    }
}

impl<const N: usize> std::ops::Add for GeneralizedForce<N> {
    type Output = Self;
    fn add(self, rhs: Self) -> Self {
        Self { base: self.base + rhs.base, joints: self.joints + rhs.joints }
    }
}

/// A generalized acceleration: the base's and the joints'.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeneralizedAcceleration<const N: usize> {
    /// Base spatial acceleration in base coordinates (rad/s², m/s²). Equals the time derivative of the
    /// components of [`State::base_velocity`]; the classical acceleration of the base origin is
    /// `v̇ + ω × v` (base axes).
    pub base: Vector6,
    /// Joint accelerations (rad/s²).
    pub joints: JointVector<N>,
}

impl<const N: usize> GeneralizedAcceleration<N> {
    /// All zero.
    pub fn zeros() -> Self {
        Self { base: Vector6::zeros(), joints: JointVector::zeros() }
    }
}
