//! Every URDF the project ships passes urdfdom's `<dynamics>` rule, so ROS, RViz, MoveIt and
//! Pinocchio can read it.
//!
//! urdfdom (`urdf_parser/src/joint.cpp`) refuses a `<dynamics>` element that has neither `damping` nor
//! `friction` ("joint dynamics element specified with no damping and no friction"), and with it the
//! whole file. An armature-only `<dynamics armature="10"/>` is exactly that. The check reads the XML
//! itself rather than going through the plant's loader, so a bug in the loader's copy of the rule
//! cannot hide a file that urdfdom would refuse.

mod common;

use std::path::{Path, PathBuf};

/// The `.urdf` files directly inside `dir`, sorted.
fn urdf_files_in(dir: &Path) -> Vec<PathBuf> {
    let entries = std::fs::read_dir(dir).unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()));
    let mut files: Vec<PathBuf> = entries
        .map(|entry| entry.expect("readable directory entry").path())
        .filter(|path| path.extension().is_some_and(|ext| ext == "urdf"))
        .collect();
    files.sort();
    files
}

/// The shipped models and every URDF the plant's tests load.
fn shipped_urdfs() -> Vec<PathBuf> {
    let mut files = urdf_files_in(&common::workspace_root().join("models"));
    files.extend(urdf_files_in(&common::test_data("")));
    files
}

/// What one file's `<dynamics>` elements give: how many there are, and a description of each one that
/// urdfdom would refuse.
struct DynamicsCheck {
    elements: usize,
    refused: Vec<String>,
}

/// Applies urdfdom's rule to every `<dynamics>` element of `urdf` (comments are not elements, so the
/// `<dynamics …/>` examples in a file's header comment are not counted).
fn check_dynamics_elements(urdf: &str) -> DynamicsCheck {
    let doc = roxmltree::Document::parse(urdf).expect("well-formed XML");
    let mut check = DynamicsCheck { elements: 0, refused: Vec::new() };
    for dynamics in doc.descendants().filter(|n| n.has_tag_name("dynamics")) {
        check.elements += 1;
        if dynamics.attribute("damping").is_none() && dynamics.attribute("friction").is_none() {
            let joint = dynamics.parent_element().and_then(|p| p.attribute("name")).unwrap_or("?");
            let line = doc.text_pos_at(dynamics.range().start).row;
            check.refused.push(format!("joint '{joint}' (line {line})"));
        }
    }
    check
}

#[test]
fn every_shipped_urdf_gives_each_dynamics_element_a_damping_or_friction() {
    let files = shipped_urdfs();
    assert!(files.contains(&common::workspace_root().join("models/space_arm.urdf")), "{files:?}");
    let mut refused = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(file).unwrap_or_else(|e| panic!("cannot read {}: {e}", file.display()));
        let check = check_dynamics_elements(&text);
        refused.extend(check.refused.iter().map(|place| format!("{}: {place}", file.display())));
    }
    assert!(
        refused.is_empty(),
        "urdfdom refuses a <dynamics> element with neither damping nor friction; add damping=\"0\" \
         friction=\"0\" beside the armature:\n  {}",
        refused.join("\n  ")
    );
}

#[test]
fn the_space_arm_check_sees_all_six_dynamics_elements() {
    // Guards against a check that passes because it finds nothing (a renamed tag, a wrong path).
    let text = std::fs::read_to_string(common::space_arm_path()).expect("models/space_arm.urdf exists");
    assert_eq!(check_dynamics_elements(&text).elements, 6);
}

#[test]
fn the_check_refuses_an_armature_only_element_and_accepts_either_attribute() {
    let robot = |dynamics: &str| format!(r#"<robot name="t"><joint name="j" type="fixed">{dynamics}</joint></robot>"#);
    let refused = check_dynamics_elements(&robot(r#"<dynamics armature="10.0"/>"#));
    assert_eq!(refused.refused, ["joint 'j' (line 1)"]);
    for allowed in [r#"<dynamics damping="0" armature="1"/>"#, r#"<dynamics friction="0"/>"#] {
        assert!(check_dynamics_elements(&robot(allowed)).refused.is_empty(), "{allowed}");
    }
}
