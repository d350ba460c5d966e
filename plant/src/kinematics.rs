//! Forward kinematics: where every body and every URDF link frame is in the world, for a state.
//!
//! The poses come from the same joint transforms the dynamics use ([`JointBody::transform`]), so a
//! viewer fed from here draws exactly the arm the simulator integrates. Nothing here is on the 1 kHz
//! path of the plant; it allocates nothing all the same, so a recorder can call it every cycle.

use crate::math::{Matrix3, UnitQuaternion, Vector3};
use crate::model::{ArmModel, JointBody, LinkFrame};
use crate::state::State;

/// A frame's pose in another frame: its axes (the columns of `axes`, ᴬR_F) and its origin (m), both
/// in the outer frame's coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// The frame's axes expressed in the outer frame (a rotation matrix).
    pub axes: Matrix3,
    /// The frame's origin in the outer frame (m).
    pub origin: Vector3,
}

impl Pose {
    /// The outer frame itself.
    pub const IDENTITY: Pose =
        Pose { axes: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0), origin: Vector3::new(0.0, 0.0, 0.0) };

    /// The pose, in this pose's outer frame, of a frame given by `inner` in this one.
    pub fn compose(&self, inner: &Pose) -> Pose {
        Pose { axes: self.axes * inner.axes, origin: self.origin + self.axes * inner.origin }
    }

    /// A point given in this frame, in the outer frame's coordinates (m).
    pub fn point(&self, local: &Vector3) -> Vector3 {
        self.origin + self.axes * local
    }

    /// The rotation as a unit quaternion (for formats that carry quaternions, such as `/tf`).
    pub fn quaternion(&self) -> UnitQuaternion {
        // The axes are a rotation to rounding, so the closed form (Shepperd's method) is exact
        // enough and, unlike the iterative `from_matrix`, cheap enough to call for every link
        // every cycle.
        UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(self.axes))
    }

    /// The child body's pose in its parent body's frame across `joint` at angle `q` (rad).
    fn across(joint: &JointBody, q: f64) -> Pose {
        // The joint's Plücker transform stores E = ᶜR_p (parent coordinates into child ones) and
        // the child's origin in the parent: the child's axes in the parent are Eᵀ.
        let x = joint.transform(q);
        Pose { axes: x.rotation().transpose(), origin: x.translation() }
    }
}

/// The world pose of every body: the base (body 0) and the body each joint moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyPoses<const N: usize> {
    /// The base's frame in the world.
    pub base: Pose,
    /// Body `i + 1`'s frame (the frame of joint `i`'s child link) in the world.
    pub links: [Pose; N],
}

impl<const N: usize> BodyPoses<N> {
    /// Body `index`'s world pose: 0 is the base, `i + 1` the body moved by joint `i`; `None` past `N`.
    pub fn body(&self, index: usize) -> Option<&Pose> {
        match index {
            0 => Some(&self.base),
            i => self.links.get(i - 1),
        }
    }

    /// The world pose of a URDF link frame (a body's own link, or one fixed to it such as `tool0`).
    pub fn link(&self, frame: &LinkFrame) -> Option<Pose> {
        self.body(frame.body()).map(|body| body.compose(frame.pose_in_body()))
    }
}

/// The world pose of every body of `model` in `state`, walking the chain from the base out.
pub fn body_poses<const N: usize>(model: &ArmModel<N>, state: &State<N>) -> BodyPoses<N> {
    let base = Pose { axes: state.base_rotation(), origin: state.base_position };
    let mut links = [Pose::IDENTITY; N];
    let mut parent = base;
    for (i, joint) in model.joints().iter().enumerate() {
        parent = parent.compose(&Pose::across(joint, state.q[i]));
        links[i] = parent;
    }
    BodyPoses { base, links }
}

/// The pose of joint `i`'s child body in its parent body's frame at angle `q` (rad): the
/// parent → child transform a `/tf` tree carries. `None` past the last joint.
pub fn joint_pose<const N: usize>(model: &ArmModel<N>, joint: usize, q: f64) -> Option<Pose> {
    model.joints().get(joint).map(|j| Pose::across(j, q))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{BaseKind, ModelLoader};

    /// Two links along x on hinges about z: the planar two-link arm of every textbook.
    fn two_link() -> ArmModel<2> {
        let link = |name: &str| {
            format!(
                r#"<link name="{name}"><inertial><origin xyz="0.5 0 0"/><mass value="1"/>
                <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>"#
            )
        };
        let urdf = format!(
            r#"<robot name="two"><link name="ground"/>{}{}<link name="tip"/>
            <joint name="a" type="continuous"><parent link="ground"/><child link="one"/><axis xyz="0 0 1"/></joint>
            <joint name="b" type="continuous"><parent link="one"/><child link="two"/><origin xyz="1 0 0"/>
              <axis xyz="0 0 1"/></joint>
            <joint name="t" type="fixed"><parent link="two"/><child link="tip"/><origin xyz="0.5 0 0"/></joint>
            </robot>"#,
            link("one"),
            link("two")
        );
        ModelLoader::new().base(BaseKind::Fixed).load_str(&urdf).expect("valid two-link arm")
    }

    #[test]
    fn the_planar_two_link_arm_puts_its_tip_where_trigonometry_does() {
        let model = two_link();
        let (a, b) = (0.7_f64, -1.9_f64);
        let state = State::<2> { q: [a, b].into(), ..State::default() };
        let poses = body_poses(&model, &state);
        let tip = poses.link(model.link_frame("tip").expect("tip is a frame")).expect("on a body");
        let expected = Vector3::new(a.cos() + 0.5 * (a + b).cos(), a.sin() + 0.5 * (a + b).sin(), 0.0);
        assert!((tip.origin - expected).norm() < 1e-15, "{:?} vs {expected:?}", tip.origin);
        let heading = tip.axes * Vector3::x();
        assert!((heading - Vector3::new((a + b).cos(), (a + b).sin(), 0.0)).norm() < 1e-15);
    }

    #[test]
    fn the_base_pose_carries_the_whole_arm() {
        let model = two_link();
        let mut state = State::<2> { q: [0.3, 0.4].into(), ..State::default() };
        let at_origin = body_poses(&model, &state);
        state.base_position = Vector3::new(1.0, -2.0, 3.0);
        state.base_orientation = UnitQuaternion::from_scaled_axis(Vector3::new(0.2, -0.5, 0.9));
        let moved = body_poses(&model, &state);
        let base = Pose { axes: state.base_rotation(), origin: state.base_position };
        for (near, far) in at_origin.links.iter().zip(&moved.links) {
            let expected = base.compose(near);
            assert!((expected.origin - far.origin).norm() < 1e-14);
            assert!((expected.axes - far.axes).norm() < 1e-14);
        }
    }

    #[test]
    fn joint_poses_chain_into_body_poses() {
        let model = two_link();
        let state = State::<2> { q: [1.1, 2.3].into(), ..State::default() };
        let poses = body_poses(&model, &state);
        let chained =
            poses.base.compose(&joint_pose(&model, 0, 1.1).unwrap()).compose(&joint_pose(&model, 1, 2.3).unwrap());
        assert!((chained.origin - poses.links[1].origin).norm() < 1e-15);
        assert_eq!(joint_pose(&model, 2, 0.0), None);
        assert_eq!(poses.body(3), None);
    }
}
