//! Error enums, one per operation: loading a model, validating a configuration, setting a state,
//! stepping the plant. Every message says what was wrong, what is allowed, and where.

use thiserror::Error;

/// Why a URDF model could not be loaded into an [`ArmModel`](crate::model::ArmModel).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ModelLoadError {
    /// The URDF file could not be read (missing, unreadable, not UTF-8).
    #[error("cannot read URDF file '{path}': {reason}")]
    FileRead {
        /// The path as given.
        path: String,
        /// The operating system's reason.
        reason: String,
    },
    /// The text is not well-formed XML or not a URDF that urdf-rs accepts.
    #[error("cannot parse URDF: {reason}")]
    UrdfParse {
        /// The parser's message.
        reason: String,
    },
    /// The robot has no `<link>`.
    #[error("URDF has no <link>: a model needs at least a base link")]
    NoLinks,
    /// A joint names a parent or child link that does not exist.
    #[error("joint '{joint}' refers to link '{link}', which is not defined by any <link>")]
    UnknownLink {
        /// The joint's name.
        joint: String,
        /// The missing link's name.
        link: String,
    },
    /// The links and joints are not one serial chain (after fixed joints are merged).
    #[error("URDF is not a serial chain: {reason}; allowed: one root link and at most one moving joint per body")]
    NotSerial {
        /// What breaks the chain, naming the links or joints involved.
        reason: String,
    },
    /// A joint type other than revolute, continuous or fixed.
    #[error("joint '{joint}' has type '{joint_type}'; allowed types: revolute, continuous, fixed")]
    UnsupportedJointType {
        /// The joint's name.
        joint: String,
        /// The type found.
        joint_type: String,
    },
    /// A `<mimic>` joint: its motion is not independent, which this simulator does not model.
    #[error("joint '{joint}' has <mimic>; mimic joints are not supported, every moving joint must be independent")]
    MimicJoint {
        /// The joint's name.
        joint: String,
    },
    /// A moving joint's `<axis xyz>` has (near) zero length.
    #[error("joint '{joint}' has a zero-length axis; allowed: any direction with length > 1e-9")]
    ZeroLengthAxis {
        /// The joint's name.
        joint: String,
    },
    /// A number that must be finite is NaN or infinite.
    #[error("{element} has a non-finite {field}; allowed: finite numbers")]
    NonFinite {
        /// The element, e.g. `link 'link_2'` or `joint 'joint_3'`.
        element: String,
        /// The attribute, e.g. `origin xyz`, `mass`.
        field: &'static str,
    },
    /// A body's mass is zero or negative (massless links are allowed only when fixed to a moving body,
    /// or as the root of a fixed-base model).
    #[error("link '{link}' has mass {mass} kg; allowed: mass > 0 (0 only for a massless frame fixed to another link)")]
    NonPositiveMass {
        /// The link (or merged body) name.
        link: String,
        /// The mass found (kg).
        mass: f64,
    },
    /// A body's rotational inertia about its centre of mass is not symmetric positive definite.
    #[error(
        "link '{link}' has an inertia tensor that is not positive definite (smallest eigenvalue {min_eigenvalue} kg m^2); allowed: all eigenvalues > 0"
    )]
    InertiaNotPositiveDefinite {
        /// The link name.
        link: String,
        /// The smallest eigenvalue of the tensor (kg m²).
        min_eigenvalue: f64,
    },
    /// The chain has a different number of moving joints than the model type expects.
    #[error("URDF has {found} moving joints ({joints}); this model type needs exactly {expected}")]
    JointCountMismatch {
        /// The number the type parameter `N` asks for.
        expected: usize,
        /// The number found.
        found: usize,
        /// The moving joints found, in chain order.
        joints: String,
    },
    /// A physical quantity outside its plausible range (see [`crate::model::limits`]): a mass, an
    /// inertia entry, a position, an angle or an axis component.
    #[error("{element} {field} = {} is out of range; allowed: {allowed}", crate::model::limits::show(*.value))]
    OutOfRange {
        /// The element, e.g. `link 'link_2'`, `joint 'joint_3'` or `body of link 'link_6'`.
        element: String,
        /// The quantity, e.g. `mass`, `inertia ixx`, `origin z`, `origin pitch`, `axis x`.
        field: String,
        /// The value found.
        value: f64,
        /// The allowed range with its unit.
        allowed: String,
    },
    /// A joint's armature (the `armature` attribute of `<dynamics>`, or a value given in code) is not a
    /// finite number from 0 to 1e6 kg m².
    #[error("joint '{joint}' has armature '{value}'; allowed: a finite number from 0 to 1e6 kg m^2")]
    InvalidArmature {
        /// The joint's name.
        joint: String,
        /// The value as written.
        value: String,
    },
}

/// Why a scenario file was refused as a whole (the format's own error, shared with the
/// controller's reader so both give the same messages).
pub use scenario_file::ScenarioFileError;

/// Why a plant configuration is not usable.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlantConfigError {
    /// The configuration file could not be read.
    #[error("cannot read configuration file '{path}': {reason}")]
    FileRead {
        /// The path as given.
        path: String,
        /// The operating system's reason.
        reason: String,
    },
    /// The file is not a regular file of at most 1 MiB, or has a top-level table other than the four.
    #[error(transparent)]
    Scenario(#[from] ScenarioFileError),
    /// The TOML is malformed, or `[plant]` has an unknown field or a field of the wrong type.
    #[error("cannot parse [plant] configuration: {reason}")]
    Parse {
        /// The TOML parser's message (names the field and line).
        reason: String,
    },
    /// A field's value is outside its allowed range.
    #[error("[plant] {field} = {value} is out of range; allowed: {allowed}")]
    OutOfRange {
        /// The field name as written in TOML.
        field: &'static str,
        /// The value found.
        value: f64,
        /// The allowed range, in words.
        allowed: &'static str,
    },
    /// `initial_q_rad` does not give one angle per joint of the model.
    #[error(
        "[plant] initial_q_rad has {given} values; the model has {joints} joints (give one per joint, or none for all zero)"
    )]
    InitialAnglesLength {
        /// Values given.
        given: usize,
        /// Joints of the model.
        joints: usize,
    },
}

/// Why a state could not be given to the plant.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum PlantSetStateError {
    /// A component of the state is NaN or infinite.
    #[error("state field '{field}' is not finite; allowed: finite numbers")]
    NotFinite {
        /// The field: `base_position`, `base_orientation`, `base_velocity`, `q` or `qd`.
        field: &'static str,
    },
    /// A fixed-base model was given a moving base.
    #[error("the model has a fixed base, so base_velocity must be zero (found norm {norm})")]
    FixedBaseMoving {
        /// Norm of the base velocity given.
        norm: f64,
    },
}

/// Why a plant step was refused or failed. The plant's state is unchanged after any of these.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum PlantStepError {
    /// The step length is not a finite number > 0.
    #[error("step length h = {h} s; allowed: finite and > 0")]
    InvalidPeriod {
        /// The step length given (s).
        h: f64,
    },
    /// The step start time is not finite.
    #[error("step start time t = {t} s; allowed: finite")]
    InvalidTime {
        /// The start time given (s).
        t: f64,
    },
    /// A joint torque is NaN or infinite.
    #[error("torque for joint {joint} is {value} N m; allowed: finite")]
    NonFiniteTorque {
        /// Joint index, 0-based.
        joint: usize,
        /// The value given (N m).
        value: f64,
    },
    /// Integration produced a non-finite state (the simulation diverged); the step was discarded.
    #[error("integration from t = {t} s produced a non-finite state; the step was discarded")]
    Diverged {
        /// Start time of the failed step (s).
        t: f64,
    },
}
