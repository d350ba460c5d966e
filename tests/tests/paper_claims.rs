//! The paper's claims, regenerated from S1, S2, S3 and S5 run in lockstep through the real pair:
//! a claim that held when this test was written must still hold.

use std::process::Command;
use tests::{binary, scratch_dir, workspace_root};

/// Claims measured to hold (see docs/reproducing-the-paper.md); each must keep holding.
const HOLDING: [&str; 6] = [
    "s1_bounds_and_convergence_before_t",
    "s1_td_error_converges",
    "s2_bounds_and_convergence_before_t",
    "s3_bounds_and_convergence_before_t",
    "s3_needs_less_torque_than_s1",
    "base_motion_and_disturbance_increase_overshoot_and_torque",
];

/// Claims measured not to hold on this model (reported, not hidden); they must still be decided.
const NOT_HOLDING: [&str; 1] = ["traditional_ppc_lets_a_state_cross_its_practical_bound"];

#[test]
fn the_claims_that_held_still_hold_for_s1_s2_s3_and_s5() {
    binary("plant", "plant");
    binary("controller", "controller");
    binary("bench", "launch");
    let out = scratch_dir("paper_claims");
    let output = Command::new(binary("paper", "report"))
        .env_remove("CARGO")
        .current_dir(workspace_root())
        .args(["--scenarios", "s1,s2,s3,s5", "--out"])
        .arg(&out)
        .output()
        .expect("run the report");
    assert!(output.status.success(), "report failed: {}", String::from_utf8_lossy(&output.stderr));
    let claims: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("claims.json")).unwrap()).unwrap();
    let claims = claims.as_array().unwrap();
    let find = |id: &str| claims.iter().find(|c| c["id"] == id).unwrap_or_else(|| panic!("claim {id} missing"));
    for id in HOLDING {
        let c = find(id);
        assert_eq!(c["holds"], true, "{id} no longer holds: {}", c["measured"]);
    }
    for id in NOT_HOLDING {
        assert!(find(id)["measured"].as_str().is_some_and(|m| !m.is_empty()));
    }
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    assert!(report.contains("| claim | scenarios | measured | holds |"), "{report}");

    // The figures of these scenarios exist as PNGs of the documented size, with content (the arm's
    // pose, two square views, is wider than the time plots).
    let figures = [
        "fig04_s1_joint_errors.png",
        "fig05_s1_velocity_errors.png",
        "fig06_s1_auxiliary_states.png",
        "fig07_s1_torques.png",
        "fig08_s1_td_errors.png",
        "fig09_s1_base_attitude.png",
        "fig10_s1_base_torques.png",
        "fig11_s2_joint_errors.png",
        "fig12_s2_torques.png",
        "fig13_s3_joint_errors.png",
        "fig14_s3_torques.png",
        "fig18_s5_joint_errors.png",
        "fig19_s5_velocity_errors.png",
        "fig20_s5_auxiliary_states.png",
        "latency_percentiles.png",
    ];
    let sized = figures.iter().map(|name| (*name, paper::plots::FIGURE_SIZE));
    for (name, size) in sized.chain([("arm_pose_s1.png", paper::arm_pose::POSE_FIGURE_SIZE)]) {
        let bytes = std::fs::read(out.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{name} is not a PNG");
        // IHDR: width and height, big-endian, at bytes 16..24.
        let width = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
        let height = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
        assert_eq!((width, height), size, "{name}");
        // A blank PNG of that size compresses to a few kB; a drawn figure with text is far larger.
        assert!(bytes.len() > 30_000, "{name} is only {} bytes", bytes.len());
        assert!(report.contains(name), "REPORT.md does not show {name}");
    }
}
