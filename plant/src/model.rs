//! The kinematic and inertial model of a serial arm on a base: what the dynamics algorithms read.
//!
//! Bodies are numbered 0 (base) to N (last link); joint `i` (0-based) connects body `i` to body `i + 1`.
//! Every body has its own frame: the URDF link frame of the first link of that body (links attached by
//! fixed joints are merged into the body they hang on). Every joint is a revolute joint about a unit axis
//! that is fixed in the child body's frame.

use std::path::Path;

use crate::error::ModelLoadError;
use crate::math::{Matrix3, Matrix6, Transform, Vector3, axis_angle_rotation, skew};
pub use crate::urdf_loader::ModelLoader;

/// How the base (body 0) moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BaseKind {
    /// A free-floating base: 6 degrees of freedom, no forces but those applied (a spacecraft).
    #[default]
    Floating,
    /// A base welded to the world: it never moves; its spatial velocity and acceleration are zero.
    Fixed,
}

/// One revolute joint and the body it moves, with everything precomputed for the step path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointBody {
    /// `Eᵀ` of the tree transform: the joint frame's axes expressed in the parent body frame (ᵖR_j).
    pub(crate) parent_rot: Matrix3,
    /// `ᵖR_j [a]×`, so that the child's axes at angle q are `ᵖR_j + sin q · this + (1 − cos q) · rot_k2`.
    pub(crate) rot_k1: Matrix3,
    /// `ᵖR_j [a]×²`.
    pub(crate) rot_k2: Matrix3,
    /// Joint frame origin in the parent body frame (m).
    pub(crate) origin: Vector3,
    /// Unit joint axis in the child body frame (equal to the joint frame).
    pub(crate) axis: Vector3,
    /// Spatial inertia of the child body at its frame origin, in its frame (kg, kg m, kg m²).
    pub(crate) inertia: Matrix6,
    /// Mass of the child body (kg).
    pub(crate) mass: f64,
    /// Armature: reflected rotor inertia added to this joint's diagonal of the mass matrix (kg m²).
    pub(crate) armature: f64,
}

impl JointBody {
    /// Builds the precomputed joint record.
    ///
    /// `parent_rot` = ᵖR_j (joint frame axes in the parent frame), `origin` (m, parent frame), `axis`
    /// unit (joint frame), `inertia` spatial at the child origin (child frame), `armature` (kg m²).
    pub(crate) fn new(
        parent_rot: Matrix3,
        origin: Vector3,
        axis: Vector3,
        inertia: Matrix6,
        mass: f64,
        armature: f64,
    ) -> Self {
        let k = skew(&axis);
        Self { parent_rot, rot_k1: parent_rot * k, rot_k2: parent_rot * k * k, origin, axis, inertia, mass, armature }
    }

    /// Plücker transform `ⁱX_λ(q)` from the parent body frame to the child body frame at joint angle
    /// `q` (rad): `E = (ᵖR_j R(a, q))ᵀ` by Rodrigues' formula, `r` = joint origin in the parent frame.
    #[inline]
    pub fn transform(&self, q: f64) -> Transform {
        let (s, c) = q.sin_cos();
        let child_axes_in_parent = self.parent_rot + self.rot_k1 * s + self.rot_k2 * (1.0 - c);
        Transform { rot: child_axes_in_parent.transpose(), trans: self.origin }
    }

    /// Unit joint axis in the child body frame; the joint's motion subspace is `S = [axis; 0]`.
    pub fn axis(&self) -> Vector3 {
        self.axis
    }

    /// Spatial inertia of the child body at its frame origin, in its frame (kg, kg m, kg m²).
    pub fn inertia(&self) -> &Matrix6 {
        &self.inertia
    }

    /// Mass of the child body (kg).
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// Armature of this joint (kg m²).
    pub fn armature(&self) -> f64 {
        self.armature
    }

    /// Joint origin in the parent body frame (m).
    pub fn origin(&self) -> Vector3 {
        self.origin
    }

    /// Axes of the joint frame at zero angle, expressed in the parent body frame (ᵖR_j).
    pub fn origin_rotation(&self) -> Matrix3 {
        self.parent_rot
    }
}

/// A serial arm of `N` revolute joints on a floating or fixed base, ready for the dynamics algorithms.
///
/// Built by [`ModelLoader`] from a URDF; the numeric data lives in fixed-size arrays so that the
/// dynamics never allocate.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmModel<const N: usize> {
    pub(crate) name: String,
    pub(crate) base_link: String,
    pub(crate) joint_names: Vec<String>,
    pub(crate) base_kind: BaseKind,
    pub(crate) base_inertia: Matrix6,
    pub(crate) base_mass: f64,
    pub(crate) joints: [JointBody; N],
    pub(crate) gravity: Vector3,
}

impl<const N: usize> ArmModel<N> {
    /// Loads a floating-base model from a URDF file (armature read from `<dynamics armature="…"/>`).
    ///
    /// Shorthand for `ModelLoader::new().load_file(path)`; see [`ModelLoader`] for the rules.
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Self, ModelLoadError> {
        ModelLoader::new().load_file(path)
    }

    /// Builds a model from parts (used by the loader and by tests that build models in code).
    ///
    /// `base_inertia`: spatial inertia of the base at its frame origin, base frame. `joints` in chain
    /// order. Gravity starts at zero.
    pub(crate) fn from_parts(
        name: String,
        base_link: String,
        joint_names: Vec<String>,
        base_kind: BaseKind,
        base_inertia: Matrix6,
        base_mass: f64,
        joints: [JointBody; N],
    ) -> Self {
        Self { name, base_link, joint_names, base_kind, base_inertia, base_mass, joints, gravity: Vector3::zeros() }
    }

    /// The robot's name from the URDF.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The URDF link whose frame is the base frame.
    pub fn base_link(&self) -> &str {
        &self.base_link
    }

    /// Names of the `N` moving joints, in chain order (base outwards).
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// Whether the base floats or is fixed.
    pub fn base_kind(&self) -> BaseKind {
        self.base_kind
    }

    /// Spatial inertia of the base body at the base frame origin, base frame (kg, kg m, kg m²).
    pub fn base_inertia(&self) -> &Matrix6 {
        &self.base_inertia
    }

    /// Mass of the base body including links fixed to it (kg).
    pub fn base_mass(&self) -> f64 {
        self.base_mass
    }

    /// Joint `i` (0-based, chain order) and the body it moves.
    pub fn joints(&self) -> &[JointBody; N] {
        &self.joints
    }

    /// Total mass of all bodies (kg).
    pub fn total_mass(&self) -> f64 {
        self.base_mass + self.joints.iter().map(|j| j.mass).sum::<f64>()
    }

    /// Armature of every joint (kg m²).
    pub fn armature(&self) -> [f64; N] {
        std::array::from_fn(|i| self.joints[i].armature)
    }

    /// Replaces every joint's armature (kg m²). Each value must be finite and ≥ 0.
    pub fn with_armature(mut self, armature: [f64; N]) -> Result<Self, ModelLoadError> {
        for (i, &a) in armature.iter().enumerate() {
            if !(a.is_finite() && a >= 0.0) {
                return Err(ModelLoadError::InvalidArmature {
                    joint: self.joint_names[i].clone(),
                    value: a.to_string(),
                });
            }
        }
        for (joint, a) in self.joints.iter_mut().zip(armature) {
            joint.armature = a;
        }
        Ok(self)
    }

    /// Gravitational acceleration in world coordinates (m/s²); zero unless set.
    pub fn gravity(&self) -> Vector3 {
        self.gravity
    }

    /// Sets the gravitational acceleration in world coordinates (m/s²), e.g. `[0, 0, −9.81]`.
    pub fn with_gravity(mut self, gravity: Vector3) -> Self {
        self.gravity = gravity;
        self
    }

    /// Builds a model in code: a base and `N` revolute joints described by [`JointSpec`].
    ///
    /// Validates like the URDF loader (unit axes, positive masses, positive-definite inertias).
    pub fn from_specs(base_kind: BaseKind, base: &BodySpec, joints: &[JointSpec; N]) -> Result<Self, ModelLoadError> {
        let base_inertia = base.spatial_inertia("base", base_kind == BaseKind::Floating)?;
        let mut names = Vec::with_capacity(N);
        let mut bodies =
            [JointBody::new(Matrix3::identity(), Vector3::zeros(), Vector3::z(), Matrix6::zeros(), 0.0, 0.0); N];
        for (i, spec) in joints.iter().enumerate() {
            let name = format!("joint_{}", i + 1);
            let norm = spec.axis.norm();
            if !norm.is_finite() {
                return Err(ModelLoadError::NonFinite { element: format!("joint '{name}'"), field: "axis" });
            }
            if norm <= 1e-9 {
                return Err(ModelLoadError::ZeroLengthAxis { joint: name });
            }
            let inertia = spec.body.spatial_inertia(&name, true)?;
            let armature = spec.armature;
            if !(armature.is_finite() && armature >= 0.0) {
                return Err(ModelLoadError::InvalidArmature { joint: name, value: armature.to_string() });
            }
            if !(spec.origin.iter().all(|v| v.is_finite()) && spec.origin_rpy.iter().all(|v| v.is_finite())) {
                return Err(ModelLoadError::NonFinite { element: format!("joint '{name}'"), field: "origin" });
            }
            bodies[i] = JointBody::new(
                rpy_matrix(&spec.origin_rpy),
                spec.origin,
                spec.axis / norm,
                inertia,
                spec.body.mass,
                armature,
            );
            names.push(name);
        }
        Ok(Self::from_parts(
            "from_specs".to_owned(),
            "base".to_owned(),
            names,
            base_kind,
            base_inertia,
            base.mass,
            bodies,
        ))
    }
}

/// Mass properties of one body for [`ArmModel::from_specs`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodySpec {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the body frame (m).
    pub com: Vector3,
    /// Rotational inertia about the centre of mass, body axes (kg m²).
    pub inertia_com: Matrix3,
}

impl BodySpec {
    /// Spatial inertia at the body origin; validates mass and inertia.
    fn spatial_inertia(&self, name: &str, needs_mass: bool) -> Result<Matrix6, ModelLoadError> {
        crate::urdf_loader::validate_mass_properties(name, self.mass, &self.com, &self.inertia_com, needs_mass)?;
        Ok(crate::math::rigid_body_inertia(self.mass, &self.com, &self.inertia_com))
    }
}

/// One revolute joint and its child body for [`ArmModel::from_specs`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointSpec {
    /// Joint origin in the parent body frame (m).
    pub origin: Vector3,
    /// Roll, pitch, yaw of the joint frame relative to the parent frame (rad, URDF convention
    /// `R = Rz(yaw) Ry(pitch) Rx(roll)`).
    pub origin_rpy: Vector3,
    /// Joint axis in the joint frame (any non-zero length; normalised).
    pub axis: Vector3,
    /// The child body, in the joint (child) frame.
    pub body: BodySpec,
    /// Armature (kg m²).
    pub armature: f64,
}

/// Rotation matrix of URDF roll-pitch-yaw angles (rad): `R = Rz(yaw) Ry(pitch) Rx(roll)`.
pub fn rpy_matrix(rpy: &Vector3) -> Matrix3 {
    axis_angle_rotation(&Vector3::z(), rpy.z)
        * axis_angle_rotation(&Vector3::y(), rpy.y)
        * axis_angle_rotation(&Vector3::x(), rpy.x)
}
