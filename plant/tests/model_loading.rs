//! Loading URDFs: the paper's arm loads as documented, other serial arms load, and each kind of bad
//! input gives its own error with a message naming what was wrong and what is allowed.

mod common;

use plant::error::ModelLoadError;
use plant::math::Vector3;
use plant::model::{ArmModel, BaseKind, ModelLoader};

/// A robot of two links joined by one joint; `joint` is the joint's inner XML and attributes.
fn one_joint(joint_type: &str, joint_body: &str, child_inertial: &str) -> String {
    format!(
        r#"<robot name="t">
  <link name="a"><inertial><mass value="5"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="b">{child_inertial}</link>
  <joint name="j" type="{joint_type}"><parent link="a"/><child link="b"/>{joint_body}</joint>
</robot>"#
    )
}

const GOOD_INERTIAL: &str = r#"<inertial><origin xyz="0.1 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>"#;

fn load1(urdf: &str) -> Result<ArmModel<1>, ModelLoadError> {
    ModelLoader::new().load_str(urdf)
}

#[test]
fn the_space_arm_loads_with_the_papers_masses_and_ten_kg_m2_armature() {
    let model = common::space_arm();
    assert_eq!(model.name(), "space_arm");
    assert_eq!(model.base_link(), "base");
    assert_eq!(model.joint_names(), ["joint_1", "joint_2", "joint_3", "joint_4", "joint_5", "joint_6"]);
    assert_eq!(model.armature(), [10.0; 6]);
    assert_eq!(model.base_mass(), 200.0);
    let masses: Vec<f64> = model.joints().iter().map(|j| j.mass()).collect();
    assert_eq!(masses, [1.2, 6.5, 6.5, 1.2, 1.2, 1.2], "tool0 is massless and merges into link 6");
    assert!((model.total_mass() - 217.8).abs() < 1e-12);
    let base = model.base_inertia();
    for i in 0..3 {
        assert_eq!(base[(i, i)], 30.0);
    }
    let axes: Vec<Vector3> = model.joints().iter().map(|j| j.axis()).collect();
    assert_eq!(axes, [Vector3::z(), Vector3::y(), Vector3::y(), Vector3::x(), Vector3::y(), Vector3::x()]);
}

#[test]
fn a_missing_file_names_the_path() {
    let err = ArmModel::<6>::from_urdf_file("/nonexistent/arm.urdf").expect_err("no such file");
    assert!(matches!(err, ModelLoadError::FileRead { .. }), "{err:?}");
    assert!(err.to_string().contains("/nonexistent/arm.urdf"), "{err}");
}

#[test]
fn malformed_xml_is_a_parse_error() {
    let err = load1("<robot name='t'><link name='a'></robot>").expect_err("malformed");
    assert!(matches!(err, ModelLoadError::UrdfParse { .. }), "{err:?}");
}

#[test]
fn a_prismatic_joint_is_refused_and_the_allowed_types_are_listed() {
    let err = load1(&one_joint(
        "prismatic",
        r#"<axis xyz="1 0 0"/><limit lower="0" upper="1" effort="1" velocity="1"/>"#,
        GOOD_INERTIAL,
    ))
    .expect_err("prismatic");
    assert_eq!(err, ModelLoadError::UnsupportedJointType { joint: "j".into(), joint_type: "prismatic".into() });
    assert!(err.to_string().contains("revolute, continuous, fixed"), "{err}");
}

#[test]
fn a_zero_length_axis_is_refused() {
    let err = load1(&one_joint("continuous", r#"<axis xyz="0 0 0"/>"#, GOOD_INERTIAL)).expect_err("zero axis");
    assert_eq!(err, ModelLoadError::ZeroLengthAxis { joint: "j".into() });
}

#[test]
fn an_unnormalised_skewed_axis_is_normalised() {
    let model = load1(&one_joint("continuous", r#"<axis xyz="0 3 4"/>"#, GOOD_INERTIAL)).expect("loads");
    assert!((model.joints()[0].axis() - Vector3::new(0.0, 0.6, 0.8)).norm() < 1e-15);
}

#[test]
fn a_negative_mass_is_refused_with_the_link_and_value() {
    let inertial =
        r#"<inertial><mass value="-1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;
    let err = load1(&one_joint("continuous", r#"<axis xyz="0 0 1"/>"#, inertial)).expect_err("negative mass");
    assert_eq!(err, ModelLoadError::NonPositiveMass { link: "b".into(), mass: -1.0 });
    assert!(err.to_string().contains("mass > 0"), "{err}");
}

#[test]
fn a_massless_moving_link_is_refused() {
    let err = load1(&one_joint("continuous", r#"<axis xyz="0 0 1"/>"#, "")).expect_err("massless moving link");
    assert_eq!(err, ModelLoadError::NonPositiveMass { link: "b".into(), mass: 0.0 });
}

#[test]
fn an_inertia_that_is_not_positive_definite_is_refused() {
    let inertial = r#"<inertial><mass value="1"/><inertia ixx="0.01" ixy="0.02" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;
    let err = load1(&one_joint("continuous", r#"<axis xyz="0 0 1"/>"#, inertial)).expect_err("indefinite");
    match err {
        ModelLoadError::InertiaNotPositiveDefinite { ref link, min_eigenvalue } => {
            assert_eq!(link, "b");
            assert!((min_eigenvalue + 0.01).abs() < 1e-12);
        }
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn a_non_finite_origin_is_refused() {
    let err = load1(&one_joint("continuous", r#"<origin xyz="nan 0 0"/><axis xyz="0 0 1"/>"#, GOOD_INERTIAL))
        .expect_err("NaN origin");
    assert_eq!(err, ModelLoadError::NonFinite { element: "joint 'j'".into(), field: "origin" });
}

#[test]
fn a_mimic_joint_is_refused() {
    let err = load1(&one_joint("continuous", r#"<axis xyz="0 0 1"/><mimic joint="other"/>"#, GOOD_INERTIAL))
        .expect_err("mimic");
    assert_eq!(err, ModelLoadError::MimicJoint { joint: "j".into() });
}

#[test]
fn a_bad_armature_value_is_refused_with_its_text() {
    for value in ["-1", "abc", "inf"] {
        let body = format!(r#"<axis xyz="0 0 1"/><dynamics damping="0" friction="0" armature="{value}"/>"#);
        let err = load1(&one_joint("continuous", &body, GOOD_INERTIAL)).expect_err("bad armature");
        assert_eq!(err, ModelLoadError::InvalidArmature { joint: "j".into(), value: value.into() });
    }
}

#[test]
fn a_dynamics_element_without_damping_or_friction_is_refused_as_urdfdom_refuses_it() {
    let body = r#"<axis xyz="0 0 1"/><dynamics armature="10"/>"#;
    let err = load1(&one_joint("continuous", body, GOOD_INERTIAL)).expect_err("armature-only <dynamics>");
    assert!(matches!(err, ModelLoadError::UrdfParse { .. }), "{err:?}");
    let message = err.to_string();
    for needed in ["joint 'j'", "neither damping nor friction", "urdfdom", r#"damping="0" friction="0""#] {
        assert!(message.contains(needed), "message lacks {needed:?}: {message}");
    }
    // urdfdom applies the rule to every joint, fixed ones included.
    let fixed = one_joint("fixed", r#"<dynamics armature="1"/>"#, GOOD_INERTIAL);
    let err = ModelLoader::new().load_str::<0>(&fixed).expect_err("armature-only <dynamics> on a fixed joint");
    assert!(err.to_string().contains("joint 'j' has a <dynamics> element with neither damping nor friction"), "{err}");
}

#[test]
fn a_dynamics_element_with_only_damping_or_only_friction_loads() {
    for dynamics in [r#"<dynamics damping="0" armature="2"/>"#, r#"<dynamics friction="0.1" armature="2"/>"#] {
        let body = format!(r#"<axis xyz="0 0 1"/>{dynamics}"#);
        let model = load1(&one_joint("continuous", &body, GOOD_INERTIAL)).expect(dynamics);
        assert_eq!(model.armature(), [2.0], "{dynamics}");
    }
}

#[test]
fn the_wrong_number_of_joints_names_the_joints_found() {
    let err = ArmModel::<2>::from_urdf_file(common::test_data("single_link.urdf")).expect_err("one joint");
    assert_eq!(err, ModelLoadError::JointCountMismatch { expected: 2, found: 1, joints: "hinge".into() });
}

#[test]
fn an_unknown_link_is_named() {
    let urdf = r#"<robot name="t">
      <link name="a"><inertial><mass value="5"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
      <joint name="j" type="continuous"><parent link="a"/><child link="ghost"/><axis xyz="0 0 1"/></joint>
    </robot>"#;
    assert_eq!(
        load1(urdf).expect_err("unknown link"),
        ModelLoadError::UnknownLink { joint: "j".into(), link: "ghost".into() }
    );
}

fn link(name: &str) -> String {
    format!(
        r#"<link name="{name}"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>"#
    )
}

fn joint(name: &str, kind: &str, parent: &str, child: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/><axis xyz="0 0 1"/></joint>"#
    )
}

#[test]
fn a_branching_tree_is_not_serial() {
    let urdf = format!(
        r#"<robot name="t">{}{}{}{}{}</robot>"#,
        link("a"),
        link("b"),
        link("c"),
        joint("j1", "continuous", "a", "b"),
        joint("j2", "continuous", "a", "c")
    );
    let err = ModelLoader::new().load_str::<2>(&urdf).expect_err("branch");
    match &err {
        ModelLoadError::NotSerial { reason } => assert!(reason.contains("j1") && reason.contains("j2"), "{reason}"),
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn two_roots_are_not_serial() {
    let urdf = format!(
        r#"<robot name="t">{}{}{}{}</robot>"#,
        link("a"),
        link("b"),
        link("c"),
        joint("j1", "continuous", "a", "b")
    );
    let err = ModelLoader::new().load_str::<1>(&urdf).expect_err("two roots");
    assert!(err.to_string().contains("2 root links (a, c)"), "{err}");
}

#[test]
fn a_link_with_two_parents_is_not_serial() {
    let urdf = format!(
        r#"<robot name="t">{}{}{}{}{}</robot>"#,
        link("a"),
        link("b"),
        link("c"),
        joint("j1", "continuous", "a", "c"),
        joint("j2", "continuous", "b", "c")
    );
    let err = ModelLoader::new().load_str::<2>(&urdf).expect_err("two parents");
    assert!(err.to_string().contains("child of two joints"), "{err}");
}

#[test]
fn fixed_side_branches_merge_into_their_body_and_keep_the_chain_serial() {
    // a -j1-> b, with a sensor fixed to b (mass 0.5 at 0.2 m along x) beside the next moving joint.
    let urdf = format!(
        r#"<robot name="t">{}{}{}
        <link name="sensor"><inertial><origin xyz="0.2 0 0"/><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
        {}{}
        <joint name="fix" type="fixed"><parent link="b"/><child link="sensor"/></joint>
        </robot>"#,
        link("a"),
        link("b"),
        link("c"),
        joint("j1", "continuous", "a", "b"),
        joint("j2", "revolute", "b", "c")
            .replace("</joint>", r#"<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#)
    );
    let model = ModelLoader::new().load_str::<2>(&urdf).expect("serial after merging");
    assert_eq!(model.joint_names(), ["j1", "j2"]);
    assert_eq!(model.joints()[0].mass(), 1.5, "b and its sensor are one body");
    // The merged body's first moment is m c = 0.5 kg × 0.2 m along x.
    let inertia = model.joints()[0].inertia();
    assert!((inertia[(2, 4)] - 0.1).abs() < 1e-15);
}

#[test]
fn a_massless_world_root_is_allowed_only_for_a_fixed_base() {
    let path = common::test_data("single_link.urdf");
    assert!(ModelLoader::new().base(BaseKind::Fixed).load_file::<1>(&path).is_ok());
    let err = ModelLoader::new().load_file::<1>(&path).expect_err("a floating base needs mass");
    assert_eq!(err, ModelLoadError::NonPositiveMass { link: "world".into(), mass: 0.0 });
}
