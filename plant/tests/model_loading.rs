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

/// An inertial block with `mass` and a diagonal inertia `ixx iyy izz`, at `xyz`.
fn inertial(mass: &str, diagonal: [&str; 3], xyz: &str) -> String {
    format!(
        r#"<inertial><origin xyz="{xyz}"/><mass value="{mass}"/><inertia ixx="{}" ixy="0" ixz="0" iyy="{}" iyz="0" izz="{}"/></inertial>"#,
        diagonal[0], diagonal[1], diagonal[2]
    )
}

/// Asserts `err` is an `OutOfRange` for `element`'s `field` with `value`, and that its message
/// names all three and the allowed range.
fn assert_out_of_range(err: &ModelLoadError, element: &str, field: &str, value: f64, allowed: &str) {
    match err {
        ModelLoadError::OutOfRange { element: e, field: f, value: v, allowed: a } => {
            assert_eq!((e.as_str(), f.as_str(), *v), (element, field, value), "{err}");
            assert!(a.contains(allowed), "{err}");
        }
        other => panic!("expected OutOfRange for {element} {field}, got {other:?}"),
    }
    let message = err.to_string();
    assert!(message.contains(element) && message.contains(field) && message.contains(allowed), "{message}");
}

#[test]
fn a_urdf_mass_of_1e300_is_refused_by_the_loader() {
    let urdf = one_joint("continuous", r#"<axis xyz="0 0 1"/>"#, &inertial("1e300", ["0.01"; 3], "0.1 0 0"));
    let err = load1(&urdf).expect_err("1e300 kg");
    assert_out_of_range(&err, "link 'b'", "mass", 1e300, "1e-6 to 1e6 kg");
    assert_eq!(
        err.to_string(),
        "link 'b' mass = 1e300 is out of range; allowed: 1e-6 to 1e6 kg (0 only for a massless frame fixed to another link)"
    );
}

#[test]
fn masses_outside_1e_6_to_1e6_kg_are_refused_and_the_bounds_themselves_load() {
    let with_mass = |m: &str| one_joint("continuous", r#"<axis xyz="0 0 1"/>"#, &inertial(m, ["0.01"; 3], "0 0 0"));
    for (text, value) in [("1e-9", 1e-9), ("2e6", 2e6)] {
        let err = load1(&with_mass(text)).expect_err(text);
        assert_out_of_range(&err, "link 'b'", "mass", value, "1e-6 to 1e6 kg");
    }
    for bound in ["1e-6", "1e6"] {
        load1(&with_mass(bound)).expect(bound);
    }
    // The base: the root link's mass.
    let urdf = one_joint("continuous", r#"<axis xyz="0 0 1"/>"#, GOOD_INERTIAL)
        .replace(r#"<mass value="5"/>"#, r#"<mass value="1e7"/>"#);
    assert_out_of_range(&load1(&urdf).expect_err("1e7 kg base"), "link 'a'", "mass", 1e7, "1e-6 to 1e6 kg");
    // A body made of links fixed together is one mass, held to the same bound.
    let heavy = |name: &str| {
        format!(
            r#"<link name="{name}"><inertial><mass value="6e5"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>"#
        )
    };
    let urdf = format!(
        r#"<robot name="t">{}{}{}<joint name="weld" type="fixed"><parent link="b"/><child link="c"/></joint>{}</robot>"#,
        link("a"),
        heavy("b"),
        heavy("c"),
        joint("j", "continuous", "a", "b")
    );
    let err = load1(&urdf).expect_err("1.2e6 kg body");
    assert_out_of_range(&err, "body of link 'b'", "mass", 1.2e6, "1e-6 to 1e6 kg");
}

#[test]
fn inertia_entries_outside_their_range_are_refused_naming_the_entry() {
    let err = load1(&one_joint("continuous", r#"<axis xyz="0 0 1"/>"#, &inertial("1", ["1e7", "1e7", "1e7"], "0 0 0")))
        .expect_err("1e7 kg m^2");
    assert_out_of_range(&err, "link 'b'", "inertia ixx", 1e7, "0 to 1e6 kg m^2");
    let huge =
        r#"<inertial><mass value="1"/><inertia ixx="1" ixy="1e300" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>"#;
    let err = load1(&one_joint("continuous", r#"<axis xyz="0 0 1"/>"#, huge)).expect_err("ixy 1e300");
    assert_out_of_range(&err, "link 'b'", "inertia ixy", 1e300, "-1e6 to 1e6 kg m^2");
    let negative = inertial("1", ["-0.01", "0.01", "0.01"], "0 0 0");
    let err = load1(&one_joint("continuous", r#"<axis xyz="0 0 1"/>"#, &negative)).expect_err("negative ixx");
    assert_out_of_range(&err, "link 'b'", "inertia ixx", -0.01, "0 to 1e6 kg m^2");
    load1(&one_joint("continuous", r#"<axis xyz="0 0 1"/>"#, &inertial("1", ["1e6"; 3], "0 0 0"))).expect("1e6 loads");
}

#[test]
fn lengths_and_positions_beyond_1e3_m_are_refused_naming_the_element_and_component() {
    let far_com = inertial("1", ["0.01"; 3], "0 2e3 0");
    let err = load1(&one_joint("continuous", r#"<axis xyz="0 0 1"/>"#, &far_com)).expect_err("inertial origin");
    assert_out_of_range(&err, "link 'b'", "inertial origin y", 2e3, "|x| <= 1e3 m");
    let err = load1(&one_joint("continuous", r#"<origin xyz="0 0 -1e300"/><axis xyz="0 0 1"/>"#, GOOD_INERTIAL))
        .expect_err("joint origin");
    assert_out_of_range(&err, "joint 'j'", "origin z", -1e300, "|x| <= 1e3 m");
    let err = load1(&one_joint("continuous", r#"<origin rpy="0 1e5 0"/><axis xyz="0 0 1"/>"#, GOOD_INERTIAL))
        .expect_err("joint rpy");
    assert_out_of_range(&err, "joint 'j'", "origin pitch", 1e5, "|angle| <= 100 rad");
    let err = load1(&one_joint("continuous", r#"<axis xyz="1e300 1e300 0"/>"#, GOOD_INERTIAL)).expect_err("axis");
    assert_out_of_range(&err, "joint 'j'", "axis x", 1e300, "|x| <= 1e3");
    load1(&one_joint("continuous", r#"<origin xyz="1e3 -1e3 0"/><axis xyz="0 0 1"/>"#, GOOD_INERTIAL))
        .expect("1e3 m loads");
}

#[test]
fn an_armature_above_1e6_kg_m2_is_refused_in_the_urdf_and_in_code() {
    let body = r#"<axis xyz="0 0 1"/><dynamics damping="0" friction="0" armature="1e7"/>"#;
    let err = load1(&one_joint("continuous", body, GOOD_INERTIAL)).expect_err("1e7 kg m^2");
    assert_eq!(err, ModelLoadError::InvalidArmature { joint: "j".into(), value: "1e7".into() });
    assert!(err.to_string().contains("0 to 1e6 kg m^2"), "{err}");
    let model = load1(&one_joint("continuous", r#"<axis xyz="0 0 1"/>"#, GOOD_INERTIAL)).unwrap();
    let err = model.clone().with_armature([2e6]).expect_err("2e6 kg m^2");
    assert!(matches!(err, ModelLoadError::InvalidArmature { .. }) && err.to_string().contains("0 to 1e6"), "{err}");
    assert_eq!(model.with_armature([1e6]).unwrap().armature(), [1e6]);
}

#[test]
fn a_urdf_path_that_is_not_a_regular_file_or_is_too_large_is_refused_before_reading() {
    for (path, kind) in [("/dev/zero", "a character device"), ("/", "a directory")] {
        let err = ArmModel::<6>::from_urdf_file(path).expect_err(path);
        assert!(matches!(err, ModelLoadError::FileRead { .. }), "{err:?}");
        assert!(err.to_string().contains(path) && err.to_string().contains(kind), "{err}");
    }
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("model_loading");
    std::fs::create_dir_all(&dir).unwrap();
    let big = dir.join("big.urdf");
    std::fs::write(&big, vec![b' '; (16 << 20) + 1]).unwrap();
    let err = ArmModel::<6>::from_urdf_file(&big).expect_err("16 MiB + 1");
    assert!(err.to_string().contains("16777217 bytes") && err.to_string().contains("16777216"), "{err}");
}
