//! The arm's pose over a run: the base and the arm drawn from the plant's own kinematics at several
//! instants, in a side view (x–z) and a top view (x–y) of the world, the base's attitude included.
//!
//! The base is drawn as the uniform cube of its mass and inertia (side √(6 I / m), the cube the
//! URDF's `<visual>` shows); the arm as the chain of its link frames' origins, from the base's centre
//! through every joint to the last link frame (`tool0` for the paper's arm).

use crate::plots::{DrawError, PALETTE, legend, mesh};
use bench::run_folder::{Columns, NoColumnError};
use ipc_types::JOINT_COUNT;
use nalgebra::Quaternion;
use plant::kinematics::body_poses;
use plant::math::{UnitQuaternion, Vector3};
use plant::model::ArmModel;
use plant::state::State;
use plotters::prelude::*;
use std::path::Path;

/// Pixel size of the pose figure: two square views side by side.
pub const POSE_FIGURE_SIZE: (u32, u32) = (1400, 760);

/// The state of the run at time `t`, from `telemetry.csv`'s columns.
pub struct Snapshot {
    /// Time (s).
    pub t: f64,
    /// The plant's state at `t` (velocities are not read: the picture needs none).
    pub state: State<JOINT_COUNT>,
}

/// The logged states nearest to each of `instants` (s), from a plant's telemetry columns.
pub fn snapshots(telemetry: &Columns, instants: &[f64]) -> Result<Vec<Snapshot>, NoColumnError> {
    let t = telemetry.column("t_s")?;
    let read = |names: &[&str]| names.iter().map(|n| telemetry.column(n)).collect::<Result<Vec<_>, _>>();
    let position = read(&["base_px_m", "base_py_m", "base_pz_m"])?;
    let attitude = read(&["base_qw", "base_qx", "base_qy", "base_qz"])?;
    let joints = (1..=JOINT_COUNT).map(|j| telemetry.column(&format!("q{j}_rad"))).collect::<Result<Vec<_>, _>>()?;
    let mut shots = Vec::new();
    for &instant in instants {
        let Some(row) = (0..t.len()).min_by(|&a, &b| (t[a] - instant).abs().total_cmp(&(t[b] - instant).abs())) else {
            break;
        };
        if shots.last().is_some_and(|s: &Snapshot| s.t == t[row]) {
            continue; // an instant past the end of a short run
        }
        let wxyz = [0, 1, 2, 3].map(|k| attitude[k][row]);
        let state = State {
            base_position: Vector3::new(position[0][row], position[1][row], position[2][row]),
            base_orientation: UnitQuaternion::from_quaternion(Quaternion::new(wxyz[0], wxyz[1], wxyz[2], wxyz[3])),
            q: std::array::from_fn::<f64, JOINT_COUNT, _>(|j| joints[j][row]).into(),
            ..State::default()
        };
        shots.push(Snapshot { t: t[row], state });
    }
    Ok(shots)
}

/// World points of one snapshot: the base cube's 12 edges and the arm's chain of frame origins.
struct Drawn {
    edges: Vec<[Vector3; 2]>,
    chain: Vec<Vector3>,
}

fn drawn(model: &ArmModel<JOINT_COUNT>, snapshot: &Snapshot) -> Drawn {
    let poses = body_poses(model, &snapshot.state);
    let inertia = model.base_inertia();
    let mean_moment = (inertia[(0, 0)] + inertia[(1, 1)] + inertia[(2, 2)]) / 3.0;
    let half = (6.0 * mean_moment / model.base_mass()).sqrt() / 2.0;
    let corner = |i: usize| {
        let sign = |bit: usize| if i & bit == 0 { -half } else { half };
        poses.base.point(&Vector3::new(sign(1), sign(2), sign(4)))
    };
    // Corners differing in one bit share an edge.
    let edges = (0..8)
        .flat_map(|i| [1, 2, 4].into_iter().filter(move |bit| i & bit == 0).map(move |bit| (i, i | bit)))
        .map(|(a, b)| [corner(a), corner(b)])
        .collect();
    // The base link's frame is the base's centre; the chain runs from there out, in body order.
    let chain = model.link_frames().iter().filter_map(|frame| poses.link(frame)).map(|pose| pose.origin).collect();
    Drawn { edges, chain }
}

/// Draws the arm at every snapshot into `path`: side view (x, z) on the left, top view (x, y) on
/// the right, one colour per instant, on equal axes.
pub fn draw_arm_poses(
    path: &Path,
    title: &str,
    model: &ArmModel<JOINT_COUNT>,
    snapshots: &[Snapshot],
) -> Result<(), DrawError> {
    let err = |e: &dyn std::fmt::Display| DrawError::new(path, e);
    let pictures: Vec<Drawn> = snapshots.iter().map(|s| drawn(model, s)).collect();
    let root = BitMapBackend::new(path, POSE_FIGURE_SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let root = root.titled(title, ("sans-serif", 24)).map_err(|e| err(&e))?;
    let views: [(&str, usize, &str); 2] = [("side view", 2, "z (m)"), ("top view", 1, "y (m)")];
    for (area, (name, vertical, y_label)) in root.split_evenly((1, 2)).iter().zip(views) {
        let project = |p: &Vector3| (p.x, p[vertical]);
        let points = pictures.iter().flat_map(|d| d.chain.iter().chain(d.edges.iter().flatten()));
        let (x, y) = square_bounds(points.map(project));
        let mut chart = ChartBuilder::on(area)
            .caption(name, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(56)
            .build_cartesian_2d(x.0..x.1, y.0..y.1)
            .map_err(|e| err(&e))?;
        mesh(&mut chart, "x (m)", y_label).map_err(|e| err(&e))?;
        for (i, (picture, snapshot)) in pictures.iter().zip(snapshots).enumerate() {
            let colour = PALETTE[i % PALETTE.len()];
            for edge in &picture.edges {
                chart
                    .draw_series(LineSeries::new(edge.iter().map(project), colour.mix(0.45).stroke_width(1)))
                    .map_err(|e| err(&e))?;
            }
            chart
                .draw_series(LineSeries::new(picture.chain.iter().map(project), colour.stroke_width(3)))
                .map_err(|e| err(&e))?
                .label(format!("t = {} s", snapshot.t))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(3)));
            chart
                .draw_series(picture.chain.iter().map(|p| Circle::new(project(p), 3, colour.filled())))
                .map_err(|e| err(&e))?;
        }
        legend(&mut chart, 13, SeriesLabelPosition::UpperRight).map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))
}

/// Axis ranges of equal length holding every point, with a margin, so that the views keep the arm's
/// proportions.
fn square_bounds(points: impl Iterator<Item = (f64, f64)>) -> ((f64, f64), (f64, f64)) {
    let mut b = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for (x, y) in points.filter(|(x, y)| x.is_finite() && y.is_finite()) {
        b = (b.0.min(x), b.1.max(x), b.2.min(y), b.3.max(y));
    }
    if !b.0.is_finite() {
        return ((-1.0, 1.0), (-1.0, 1.0));
    }
    let half = ((b.1 - b.0).max(b.3 - b.2) / 2.0 + 0.3).max(0.5);
    let (cx, cy) = ((b.0 + b.1) / 2.0, (b.2 + b.3) / 2.0);
    ((cx - half, cx + half), (cy - half, cy + half))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_bounds_hold_every_point_on_equal_axes() {
        let ((x0, x1), (y0, y1)) = square_bounds([(0.0, 0.0), (4.0, 1.0), (2.0, -1.0)].into_iter());
        assert!((x1 - x0 - (y1 - y0)).abs() < 1e-12);
        assert!(x0 < 0.0 && x1 > 4.0 && y0 < -1.0 && y1 > 1.0);
    }

    #[test]
    fn the_stretched_arm_reaches_from_the_base_along_x() {
        let model: ArmModel<JOINT_COUNT> =
            ArmModel::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/space_arm.urdf"))
                .expect("the shipped model loads");
        let picture = drawn(&model, &Snapshot { t: 0.0, state: State::default() });
        // base centre, six joints, tool0: at q = 0 the arm stands 0.7 m up, then reaches 4.2 m along +x.
        assert_eq!(picture.chain.len(), 8);
        let tip = picture.chain.last().unwrap();
        assert!((tip - Vector3::new(4.2, 0.0, 0.7)).norm() < 1e-12, "{tip:?}");
        assert_eq!(picture.edges.len(), 12);
        let side = (picture.edges[0][0] - picture.edges[0][1]).norm();
        assert!((side - 0.9487).abs() < 1e-3, "{side}");
    }
}
