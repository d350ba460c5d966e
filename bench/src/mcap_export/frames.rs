//! The messages of [`TOPIC_TF`](super::TOPIC_TF) and [`TOPIC_ROBOT_DESCRIPTION`](super::TOPIC_ROBOT_DESCRIPTION):
//! where every URDF link is, each cycle, and the URDF itself, so that Foxglove's 3D panel draws the
//! arm from the recording alone.
//!
//! The transforms come from the plant's own kinematics ([`plant::kinematics::joint_pose`] and the
//! model's [`LinkFrame`]s), never from a second implementation: `world` → base from the state's
//! base pose, each joint's parent → child link from its angle, and each fixed frame (`tool0`) from
//! its pose in its body.

use super::JOINTS;
use super::plant_state::{P_ORIENTATION, P_POSITION, P_Q};
use foxglove::Encode;
use foxglove::messages::{FrameTransform, FrameTransforms, Quaternion, Timestamp, Vector3};
use plant::kinematics::{Pose, joint_pose};
use plant::model::ArmModel;
use std::path::{Path, PathBuf};

/// The root frame of the tree: the inertial frame the base's pose is given in.
pub const WORLD_FRAME: &str = "world";

/// A message of [`TOPIC_ROBOT_DESCRIPTION`](super::TOPIC_ROBOT_DESCRIPTION): the URDF text, in the
/// field `data` as ROS's `std_msgs/String` has it (what Foxglove's URDF layer reads from a topic).
#[derive(Debug, Clone, Encode)]
pub(super) struct RobotDescription {
    /// The URDF file's text.
    pub(super) data: String,
}

/// The arm's frame tree: one `FrameTransforms` message per telemetry row.
pub(super) struct FrameTree {
    model: ArmModel<JOINTS>,
    /// The message, its frame names filled in once and its numbers each row (no allocation per
    /// row): `world` → base, then one transform per joint, then the fixed frames.
    message: FrameTransforms,
    /// The frames fixed in a body without being its own link: their poses in their bodies.
    fixed_poses: Vec<Pose>,
}

/// The model a run's scenario names, and its URDF text.
pub(super) struct RunModel {
    /// The frame tree of the model.
    pub(super) tree: FrameTree,
    /// The URDF file.
    pub(super) urdf_path: PathBuf,
    /// Its text.
    pub(super) urdf: String,
}

impl RunModel {
    /// Loads the model of the scenario `scenario`; `None` (noted) if it cannot be read, so the
    /// frame channels are left empty rather than the file not written.
    pub(super) fn load(scenario: &Path, notes: &mut Vec<String>) -> Option<Self> {
        let mut note = |what: String| {
            notes.push(format!("{what}: /tf and /robot_description have no messages"));
            None
        };
        let config = match plant::config::PlantConfig::from_toml_file(scenario) {
            Ok(config) => config,
            Err(e) => return note(format!("scenario {}: {e}", scenario.display())),
        };
        let dir = scenario.parent().unwrap_or(Path::new("."));
        let urdf_path = if config.model.is_absolute() { config.model.clone() } else { dir.join(&config.model) };
        let urdf = match std::fs::read_to_string(&urdf_path) {
            Ok(text) => text,
            Err(e) => return note(format!("model {}: cannot read ({e})", urdf_path.display())),
        };
        match config.load_model::<JOINTS>(dir) {
            Ok(model) => Some(Self { tree: FrameTree::new(model), urdf_path, urdf }),
            Err(e) => note(format!("model {}: {e}", urdf_path.display())),
        }
    }
}

impl FrameTree {
    /// The tree of `model`'s link frames.
    pub(super) fn new(model: ArmModel<JOINTS>) -> Self {
        let mut body_frames: Vec<String> = Vec::with_capacity(JOINTS + 1);
        let mut fixed = Vec::new();
        // In body order, each body's own link first (ArmModel::link_frames).
        for frame in model.link_frames() {
            if frame.body() == body_frames.len() {
                body_frames.push(frame.name().to_owned());
            } else {
                fixed.push((frame.body(), frame.name().to_owned(), *frame.pose_in_body()));
            }
        }
        let link = |parent: &str, child: &str| FrameTransform {
            timestamp: None,
            parent_frame_id: parent.to_owned(),
            child_frame_id: child.to_owned(),
            translation: None,
            rotation: None,
        };
        let mut transforms = vec![link(WORLD_FRAME, &body_frames[0])];
        transforms.extend(body_frames.windows(2).map(|pair| link(&pair[0], &pair[1])));
        let mut fixed_poses = Vec::new();
        for (body, name, pose) in fixed {
            if let Some(parent) = body_frames.get(body) {
                transforms.push(link(parent, &name));
                fixed_poses.push(pose);
            }
        }
        Self { model, message: FrameTransforms { transforms }, fixed_poses }
    }

    /// The transforms of a `telemetry.csv` row (the state at the start of the cycle), stamped
    /// `log_time_ns`: `world` → base, one per joint, one per fixed frame.
    pub(super) fn transforms(&mut self, row: &[f64], log_time_ns: u64) -> &FrameTransforms {
        let stamp = Some(timestamp(log_time_ns));
        let (p, o) = (&row[P_POSITION..], &row[P_ORIENTATION..]);
        let mut poses = self.message.transforms.iter_mut();
        if let Some(base) = poses.next() {
            // The row's own quaternion (scalar first), not one recomputed from a matrix.
            set(base, stamp, Vector3 { x: p[0], y: p[1], z: p[2] }, Quaternion { w: o[0], x: o[1], y: o[2], z: o[3] });
        }
        for (joint, transform) in (0..JOINTS).zip(poses.by_ref()) {
            if let Some(pose) = joint_pose(&self.model, joint, row[P_Q + joint]) {
                set(transform, stamp, translation(&pose), rotation(&pose));
            }
        }
        for (pose, transform) in self.fixed_poses.iter().zip(poses) {
            set(transform, stamp, translation(pose), rotation(pose));
        }
        &self.message
    }
}

fn set(transform: &mut FrameTransform, stamp: Option<Timestamp>, translation: Vector3, rotation: Quaternion) {
    transform.timestamp = stamp;
    transform.translation = Some(translation);
    transform.rotation = Some(rotation);
}

/// A log time as the message's timestamp.
fn timestamp(ns: u64) -> Timestamp {
    let sec = u32::try_from(ns / 1_000_000_000).unwrap_or(u32::MAX);
    Timestamp::new(sec, (ns % 1_000_000_000) as u32)
}

fn translation(pose: &Pose) -> Vector3 {
    Vector3 { x: pose.origin.x, y: pose.origin.y, z: pose.origin.z }
}

fn rotation(pose: &Pose) -> Quaternion {
    let q = pose.quaternion();
    Quaternion { w: q.w, x: q.i, y: q.j, z: q.k }
}

#[cfg(test)]
mod tests {
    use super::*;
    use plant::math::Vector3 as V3;

    fn model() -> ArmModel<JOINTS> {
        let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/space_arm.urdf");
        ArmModel::from_urdf_file(urdf).expect("the space arm loads")
    }

    /// The tool frame's world position, composed along the message's transforms.
    fn tool_position(message: &FrameTransforms) -> V3 {
        let mut pose = Pose::IDENTITY;
        for t in &message.transforms {
            let (v, r) = (t.translation.as_ref().unwrap(), t.rotation.as_ref().unwrap());
            let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(r.w, r.x, r.y, r.z));
            pose = pose.compose(&Pose { axes: *q.to_rotation_matrix().matrix(), origin: V3::new(v.x, v.y, v.z) });
        }
        pose.origin
    }

    #[test]
    fn the_tree_has_every_link_once_and_puts_the_tool_where_the_plants_kinematics_does() {
        let mut tree = FrameTree::new(model());
        // A row: t, base position, base attitude (30° about z), velocities, joint angles.
        let (angle, q) = (std::f64::consts::FRAC_PI_6, [0.3, -0.7, 1.1, 0.2, -0.4, 0.9]);
        let mut row = vec![0.0; 17 + 3 * JOINTS];
        row[P_POSITION..P_POSITION + 3].copy_from_slice(&[0.5, -0.2, 0.1]);
        row[P_ORIENTATION..P_ORIENTATION + 4].copy_from_slice(&[(angle / 2.0).cos(), 0.0, 0.0, (angle / 2.0).sin()]);
        row[P_Q..P_Q + JOINTS].copy_from_slice(&q);
        let message = tree.transforms(&row, 1_500_000_000).clone();
        let children: Vec<&str> = message.transforms.iter().map(|t| t.child_frame_id.as_str()).collect();
        assert_eq!(children, ["base", "link_1", "link_2", "link_3", "link_4", "link_5", "link_6", "tool0"]);
        assert_eq!(message.transforms[0].parent_frame_id, WORLD_FRAME);
        assert!(message.transforms.iter().all(|t| t.timestamp == Some(Timestamp::new(1, 500_000_000))));

        let model = model();
        let state = plant::state::State {
            base_position: V3::new(0.5, -0.2, 0.1),
            base_orientation: nalgebra::UnitQuaternion::from_axis_angle(&V3::z_axis(), angle),
            q: q.into(),
            ..Default::default()
        };
        let tool = model.link_frame("tool0").expect("tool0");
        let want = plant::kinematics::body_poses(&model, &state).link(tool).expect("on the arm").origin;
        assert!((tool_position(&message) - want).norm() < 1e-12, "{} vs {want}", tool_position(&message));
    }
}
