//! The kinematic and inertial model of a serial arm on a base: what the dynamics algorithms read.
//!
//! Bodies are numbered 0 (base) to N (last link); joint `i` (0-based) connects body `i` to body `i + 1`.
//! Every body has its own frame: the URDF link frame of the first link of that body (links attached by
//! fixed joints are merged into the body they hang on). Every joint is a revolute joint about a unit axis
//! that is fixed in the child body's frame.
//!
//! This module knows nothing of URDF: the URDF reader (`urdf_loader.rs`) builds these types and adds the
//! loading methods to [`ModelLoader`] and [`ArmModel`], so the dependency runs one way only.

use crate::error::ModelLoadError;
use crate::kinematics::Pose;
use crate::math::kernel::{M3, Rigid, Sym6, V3};
use crate::math::{Axis, Matrix3, Matrix6, Rotation, Transform, Vector3, skew};

/// Plausible ranges of the model's physical parameters, checked by the URDF loader and by
/// [`ArmModel::with_armature`] (documented in `plant/README.md`).
pub mod limits {
    /// Smallest mass of a link or body that carries mass, kg (0 is allowed only for massless frames).
    pub const MIN_MASS_KG: f64 = 1e-6;
    /// Largest mass of a link or of a body (links fixed together, the base included), kg.
    pub const MAX_MASS_KG: f64 = 1e6;
    /// Largest diagonal entry (moment) of a rotational inertia tensor, and largest magnitude of a
    /// product of inertia, kg m².
    pub const MAX_INERTIA_KG_M2: f64 = 1e6;
    /// Largest magnitude of a position component (joint origins, centres of mass), m.
    pub const MAX_ABS_POSITION_M: f64 = 1e3;
    /// Largest magnitude of a roll, pitch or yaw angle, rad.
    pub const MAX_ABS_ANGLE_RAD: f64 = 100.0;
    /// Largest magnitude of a component of a joint axis as written (it is normalised).
    pub const MAX_ABS_AXIS_COMPONENT: f64 = 1e3;
    /// Largest armature, kg m².
    pub const MAX_ARMATURE_KG_M2: f64 = 1e6;
    /// Largest URDF file read, bytes (16 MiB); the paper's arm is a few kilobytes. Larger files, and
    /// paths that are not regular files, are refused before reading.
    pub const MAX_URDF_FILE_BYTES: u64 = 16 << 20;

    /// A value as messages print it: plain for ordinary magnitudes, exponent form otherwise
    /// (`1e300`, not 301 digits).
    pub(crate) fn show(value: f64) -> String {
        let magnitude = value.abs();
        if value == 0.0 || !value.is_finite() || (1e-4..1e7).contains(&magnitude) {
            value.to_string()
        } else {
            format!("{value:e}")
        }
    }
}

/// Loads URDF models (builder: set options, then `load_file` or `load_str`).
///
/// The options live here; the loading methods [`load_file`](ModelLoader::load_file) and
/// [`load_str`](ModelLoader::load_str) are added by the URDF reader (`urdf_loader.rs`), and `load_str`
/// lists the rules a URDF must follow.
///
/// ```
/// use plant::model::{ArmModel, BaseKind, ModelLoader};
/// let urdf = r#"<robot name="one">
///   <link name="world"/>
///   <link name="bar"><inertial><origin xyz="0.5 0 0"/><mass value="2"/>
///     <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.2"/></inertial></link>
///   <joint name="hinge" type="continuous"><parent link="world"/><child link="bar"/>
///     <axis xyz="0 0 1"/><dynamics damping="0" friction="0" armature="0.5"/></joint>
/// </robot>"#;
/// let model: ArmModel<1> = ModelLoader::new().base(BaseKind::Fixed).load_str(urdf)?;
/// assert_eq!(model.armature(), [0.5]);
/// # Ok::<(), plant::error::ModelLoadError>(())
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ModelLoader {
    pub(crate) base: BaseKind,
}

impl ModelLoader {
    /// A loader for floating-base models.
    pub fn new() -> Self {
        Self::default()
    }

    /// Chooses a floating (default) or fixed base.
    pub fn base(mut self, base: BaseKind) -> Self {
        self.base = base;
        self
    }
}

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
    /// `(ᵖR_j)ᵀ`: transpose of the joint frame's axes expressed in the parent body frame.
    pub(crate) rot0_t: M3,
    /// `(ᵖR_j [a]×)ᵀ`, so that `E(q) = rot0_t + sin q · rot1_t + (1 − cos q) · rot2_t`.
    pub(crate) rot1_t: M3,
    /// `(ᵖR_j [a]×²)ᵀ`.
    pub(crate) rot2_t: M3,
    /// `Some(k)` when `ᵖR_j = 1` and the joint axis is coordinate axis `k`: then `E(q) = R_k(q)ᵀ` is a
    /// plane rotation and the transform takes the cheap form.
    pub(crate) planar: Option<Axis>,
    /// Joint frame origin in the parent body frame (m).
    pub(crate) origin: V3,
    /// Unit joint axis in the child body frame (equal to the joint frame).
    pub(crate) axis: V3,
    /// Spatial inertia of the child body at its frame origin, in its frame (kg, kg m, kg m²).
    pub(crate) inertia: Sym6,
    /// The same inertia in structured form.
    pub(crate) rigid: Rigid,
    /// Armature: reflected rotor inertia added to this joint's diagonal of the mass matrix (kg m²).
    pub(crate) armature: f64,
}

impl JointBody {
    /// Builds the precomputed joint record.
    ///
    /// `parent_rot` = ᵖR_j (joint frame axes in the parent frame), `origin` (m, parent frame), `axis`
    /// unit (joint frame), `inertia` spatial at the child origin (child frame), `armature` (kg m²).
    pub(crate) fn new(parent_rot: Matrix3, origin: Vector3, axis: Vector3, inertia: Matrix6, armature: f64) -> Self {
        let k = skew(&axis);
        let inertia = Sym6::from_na(&inertia);
        let planar = if parent_rot == Matrix3::identity() {
            [(Vector3::x(), Axis::X), (Vector3::y(), Axis::Y), (Vector3::z(), Axis::Z)]
                .into_iter()
                .find_map(|(unit, k)| (axis == unit).then_some(k))
        } else {
            None
        };
        Self {
            rot0_t: M3::from_na(&parent_rot.transpose()),
            rot1_t: M3::from_na(&(parent_rot * k).transpose()),
            rot2_t: M3::from_na(&(parent_rot * k * k).transpose()),
            planar,
            origin: V3::from_na(&origin),
            axis: V3::from_na(&axis),
            inertia,
            rigid: Rigid::from_sym(&inertia),
            armature,
        }
    }

    /// Plücker transform `ⁱX_λ(q)` from the parent body frame to the child body frame at joint angle
    /// `q` (rad): `E = (ᵖR_j R(a, q))ᵀ` with Rodrigues' `R(a, q) = 1 + sin q [a]× + (1 − cos q)[a]×²`,
    /// `r` = joint origin in the parent frame (m).
    #[inline(always)]
    pub fn transform(&self, q: f64) -> Transform {
        let (s, c) = q.sin_cos();
        let e = match self.planar {
            Some(axis) => Rotation::Planar { axis, c, s },
            None => Rotation::General(self.rot0_t + self.rot1_t * s + self.rot2_t * (1.0 - c)),
        };
        Transform { e, r: self.origin }
    }

    /// Unit joint axis in the child body frame; the joint's motion subspace is `S = [axis; 0]`.
    pub fn axis(&self) -> Vector3 {
        self.axis.to_na()
    }

    /// Spatial inertia of the child body at its frame origin, in its frame (kg, kg m, kg m²).
    pub fn inertia(&self) -> Matrix6 {
        self.inertia.to_na()
    }

    /// Mass of the child body (kg).
    pub fn mass(&self) -> f64 {
        self.rigid.mass
    }

    /// Armature of this joint (kg m²).
    pub fn armature(&self) -> f64 {
        self.armature
    }

    /// Joint origin in the parent body frame (m).
    pub fn origin(&self) -> Vector3 {
        self.origin.to_na()
    }

    /// Axes of the joint frame at zero angle, expressed in the parent body frame (ᵖR_j).
    pub fn origin_rotation(&self) -> Matrix3 {
        self.rot0_t.to_na().transpose()
    }
}

/// A URDF link's frame, fixed in one body: the body's own link (at the body's origin) or a link hung
/// on it by fixed joints (`tool0`, sensor frames). The dynamics never read these; viewers and
/// recorders place the links with them ([`crate::kinematics::BodyPoses::link`]).
#[derive(Debug, Clone, PartialEq)]
pub struct LinkFrame {
    pub(crate) name: String,
    pub(crate) body: usize,
    pub(crate) pose_in_body: Pose,
}

impl LinkFrame {
    /// The URDF link's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The body it is fixed in: 0 is the base, `i + 1` the body moved by joint `i`.
    pub fn body(&self) -> usize {
        self.body
    }

    /// Its pose in that body's frame (the identity for the body's own link).
    pub fn pose_in_body(&self) -> &Pose {
        &self.pose_in_body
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
    pub(crate) base_inertia: Sym6,
    pub(crate) base_rigid: Rigid,
    pub(crate) joints: [JointBody; N],
    pub(crate) gravity: Vector3,
    pub(crate) link_frames: Vec<LinkFrame>,
}

impl<const N: usize> ArmModel<N> {
    /// Builds a model from parts (used by the loader and by tests that build models in code).
    ///
    /// `base_inertia`: spatial inertia of the base at its frame origin, base frame. `joints` in chain
    /// order. `link_frames`: every URDF link, in body order. Gravity starts at zero.
    pub(crate) fn from_parts(
        name: String,
        base_link: String,
        joint_names: Vec<String>,
        base_kind: BaseKind,
        base_inertia: Matrix6,
        joints: [JointBody; N],
        link_frames: Vec<LinkFrame>,
    ) -> Self {
        let base_inertia = Sym6::from_na(&base_inertia);
        Self {
            name,
            base_link,
            joint_names,
            base_kind,
            base_inertia,
            base_rigid: Rigid::from_sym(&base_inertia),
            joints,
            gravity: Vector3::zeros(),
            link_frames,
        }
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
    pub fn base_inertia(&self) -> Matrix6 {
        self.base_inertia.to_na()
    }

    /// Mass of the base body including links fixed to it (kg).
    pub fn base_mass(&self) -> f64 {
        self.base_rigid.mass
    }

    /// Joint `i` (0-based, chain order) and the body it moves.
    pub fn joints(&self) -> &[JointBody; N] {
        &self.joints
    }

    /// Total mass of all bodies (kg).
    pub fn total_mass(&self) -> f64 {
        self.base_mass() + self.joints.iter().map(JointBody::mass).sum::<f64>()
    }

    /// Armature of every joint (kg m²).
    pub fn armature(&self) -> [f64; N] {
        std::array::from_fn(|i| self.joints[i].armature)
    }

    /// Replaces every joint's armature (kg m²). Each value must be finite, from 0 to
    /// [`limits::MAX_ARMATURE_KG_M2`].
    pub fn with_armature(mut self, armature: [f64; N]) -> Result<Self, ModelLoadError> {
        for (i, &a) in armature.iter().enumerate() {
            if !(a.is_finite() && (0.0..=limits::MAX_ARMATURE_KG_M2).contains(&a)) {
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

    /// Every URDF link's frame, in body order from the base (within a body, its own link first).
    pub fn link_frames(&self) -> &[LinkFrame] {
        &self.link_frames
    }

    /// The frame of the URDF link called `name`, if the model has one.
    pub fn link_frame(&self, name: &str) -> Option<&LinkFrame> {
        self.link_frames.iter().find(|frame| frame.name == name)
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
}
