//! Free-floating space manipulator simulator: the physics the controller is tested against.
//!
//! - [`model`]: the arm and base, loaded from URDF ([`model::ModelLoader`]), armature included;
//! - [`dynamics`]: Featherstone's ABA, CRBA and RNEA on a floating (or fixed) base, plus momentum and
//!   kinetic energy;
//! - [`integrator`]: RK4 with the base orientation kept a unit quaternion;
//! - [`kinematics`]: the world pose of every body and URDF link frame (for viewers and records);
//! - [`environment`]: the base attitude PD loop and the sinusoidal disturbance;
//! - [`config`]: the `[plant]` table of a scenario file;
//! - [`telemetry`]: one record per step and its CSV form;
//! - [`Plant`]: all of it together, stepped once per control period.
//!
//! Frames and units: SI throughout; spatial vectors `[angular; linear]`; base velocity in the base frame;
//! base orientation a base-to-world unit quaternion (see [`state`]). No IPC here: the plant process is a
//! thin adapter around [`Plant::step`].

pub mod config;
pub mod dynamics;
pub mod environment;
pub mod error;
pub mod integrator;
pub mod kinematics;
pub mod math;
pub mod model;
mod plant;
pub mod run_config;
pub mod state;
pub mod telemetry;
mod urdf_loader;

pub use plant::Plant;

/// Number of joints of the paper's arm.
pub const SPACE_ARM_JOINTS: usize = 6;

/// The plant of the paper's 6-joint arm.
pub type SpaceArmPlant = Plant<SPACE_ARM_JOINTS>;
