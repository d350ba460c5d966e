//! The plant's forward kinematics against an independent implementation: Pinocchio 4.1 on the same
//! URDF.
//!
//! `tests/data/pinocchio_frames.csv` holds, for the 24 random states of `pinocchio_reference.csv`,
//! the world pose of every link frame from Pinocchio's `framesForwardKinematics`, written by
//! `tests/data/pinocchio_frames.py`. The frames a viewer draws and a `/tf` record carries come from
//! [`plant::kinematics`], so this is the check that they put the arm where the physics has it.

mod common;

use plant::kinematics::body_poses;
use plant::math::{JointVector, Matrix3, UnitQuaternion, Vector3};
use plant::state::State;

const FRAMES: [&str; 8] = ["base", "link_1", "link_2", "link_3", "link_4", "link_5", "link_6", "tool0"];

/// One state and Pinocchio's world pose (origin, rotation) of each of [`FRAMES`].
struct Case {
    state: State<6>,
    frames: Vec<(Vector3, Matrix3)>,
}

fn read_cases() -> Vec<Case> {
    common::reference_rows("pinocchio_frames.csv")
        .into_iter()
        .map(|v| {
            assert_eq!(v.len(), 13 + 12 * FRAMES.len());
            let state = State {
                base_position: Vector3::new(v[0], v[1], v[2]),
                base_orientation: UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(v[3], v[4], v[5], v[6])),
                q: JointVector::from_column_slice(&v[7..13]),
                ..State::default()
            };
            let frames = v[13..]
                .chunks(12)
                .map(|f| (Vector3::new(f[0], f[1], f[2]), Matrix3::from_row_slice(&f[3..12])))
                .collect();
            Case { state, frames }
        })
        .collect()
}

#[test]
fn every_link_frame_is_where_pinocchio_puts_it() {
    let model = common::space_arm();
    let cases = read_cases();
    assert_eq!(cases.len(), 24);
    let names: Vec<&str> = model.link_frames().iter().map(|f| f.name()).collect();
    assert_eq!(names, FRAMES, "every URDF link, in body order");
    let mut worst = (0.0_f64, 0.0_f64);
    for (i, case) in cases.iter().enumerate() {
        let poses = body_poses(&model, &case.state);
        for (frame, (origin, rotation)) in model.link_frames().iter().zip(&case.frames) {
            let pose = poses.link(frame).expect("every frame is on a body");
            let (position_error, rotation_error) = ((pose.origin - origin).norm(), (pose.axes - rotation).norm());
            assert!(
                position_error < 1e-12 && rotation_error < 1e-12,
                "case {i}, frame {}: position off by {position_error:e} m, rotation by {rotation_error:e}",
                frame.name()
            );
            worst = (worst.0.max(position_error), worst.1.max(rotation_error));
        }
    }
    eprintln!("worst position error {:e} m, worst rotation error {:e}", worst.0, worst.1);
}

#[test]
fn tool0_is_the_tip_of_link_6_and_the_base_frame_is_the_base() {
    let model = common::space_arm();
    let tool = model.link_frame("tool0").expect("tool0 is kept as a frame");
    assert_eq!(tool.body(), 6);
    assert_eq!(tool.pose_in_body().origin, Vector3::new(0.2, 0.0, 0.0));
    let base = model.link_frame("base").expect("the base link");
    assert_eq!((base.body(), base.pose_in_body().origin), (0, Vector3::zeros()));
    assert!(model.link_frame("no_such_link").is_none());
}
