//! The arm a viewer draws is the arm the simulator integrates.
//!
//! Every link of `models/space_arm.urdf` that has mass carries one `<visual>` whose shape, taken as a
//! uniform solid of the link's mass, has the link's centre of mass and inertia tensor. A viewer
//! (Foxglove, RViz) therefore shows booms as long and as thick as the dynamics has them. The check
//! reads the XML itself, as `urdfdom_compatibility.rs` does, so it does not depend on what the plant's
//! loader keeps of `<visual>` (it keeps nothing: visuals do not change the physics).

mod common;

use nalgebra::{Matrix3, Rotation3, Vector3};

/// Relative tolerance: the file writes the box side with four decimals (0.9487 for sqrt(0.9)).
const RELATIVE_TOLERANCE: f64 = 1e-4;

/// A link's mass properties or a shape's, in the link frame.
#[derive(Debug)]
struct MassProperties {
    centre: Vector3<f64>,
    inertia: Matrix3<f64>,
}

fn numbers(text: &str) -> Vec<f64> {
    text.split_whitespace().map(|x| x.parse().unwrap_or_else(|e| panic!("'{x}' is not a number: {e}"))).collect()
}

fn vector_attribute(node: roxmltree::Node, name: &str) -> Vector3<f64> {
    let values = numbers(node.attribute(name).unwrap_or("0 0 0"));
    assert_eq!(values.len(), 3, "{name}='{values:?}'");
    Vector3::new(values[0], values[1], values[2])
}

fn number_attribute(node: roxmltree::Node, name: &str) -> f64 {
    numbers(node.attribute(name).unwrap_or_else(|| panic!("<{}> has no {name}", node.tag_name().name())))[0]
}

fn child<'a>(node: roxmltree::Node<'a, 'a>, tag: &str) -> Option<roxmltree::Node<'a, 'a>> {
    node.children().find(|n| n.has_tag_name(tag))
}

/// The `<origin>` of `element` as (translation, rotation); URDF's rpy is fixed-axis roll, pitch, yaw.
fn origin(element: roxmltree::Node) -> (Vector3<f64>, Rotation3<f64>) {
    match child(element, "origin") {
        Some(o) => {
            let rpy = vector_attribute(o, "rpy");
            (vector_attribute(o, "xyz"), Rotation3::from_euler_angles(rpy.x, rpy.y, rpy.z))
        }
        None => (Vector3::zeros(), Rotation3::identity()),
    }
}

/// `<inertial>` of a link: mass, and inertia about the centre of mass in the link frame.
fn inertial(link: roxmltree::Node) -> Option<(f64, MassProperties)> {
    let inertial = child(link, "inertial")?;
    let mass = number_attribute(child(inertial, "mass")?, "value");
    let i = child(inertial, "inertia")?;
    let at = |name| number_attribute(i, name);
    let local =
        Matrix3::new(at("ixx"), at("ixy"), at("ixz"), at("ixy"), at("iyy"), at("iyz"), at("ixz"), at("iyz"), at("izz"));
    let (centre, rotation) = origin(inertial);
    let inertia = rotation.matrix() * local * rotation.matrix().transpose();
    Some((mass, MassProperties { centre, inertia }))
}

/// A uniform solid of `mass` in the shape of `<visual>`'s geometry, in the link frame.
fn shape_properties(visual: roxmltree::Node, mass: f64) -> Result<MassProperties, String> {
    let geometry = child(visual, "geometry").ok_or("a <visual> without <geometry>")?;
    let shape = geometry.children().find(|n| n.is_element()).ok_or("an empty <geometry>")?;
    let local = match shape.tag_name().name() {
        "box" => {
            let s = vector_attribute(shape, "size");
            let m = mass / 12.0;
            Matrix3::from_diagonal(&Vector3::new(
                m * (s.y * s.y + s.z * s.z),
                m * (s.x * s.x + s.z * s.z),
                m * (s.x * s.x + s.y * s.y),
            ))
        }
        "cylinder" => {
            // Along the shape's own z axis, as URDF defines it.
            let (r, l) = (number_attribute(shape, "radius"), number_attribute(shape, "length"));
            let transverse = mass * (3.0 * r * r + l * l) / 12.0;
            Matrix3::from_diagonal(&Vector3::new(transverse, transverse, mass * r * r / 2.0))
        }
        other => return Err(format!("a <{other}>, whose mass properties this check does not know")),
    };
    let (centre, rotation) = origin(visual);
    Ok(MassProperties { centre, inertia: rotation.matrix() * local * rotation.matrix().transpose() })
}

/// Why `visual` does not match `link`'s mass properties, if it does not.
fn mismatch(link: &MassProperties, shape: &MassProperties) -> Option<String> {
    let scale = link.inertia.norm().max(1e-12);
    let inertia_error = (link.inertia - shape.inertia).norm() / scale;
    let centre_error = (link.centre - shape.centre).norm();
    (inertia_error > RELATIVE_TOLERANCE || centre_error > 1e-9).then(|| {
        format!(
            "shape centre {:?} inertia {:?}, link centre {:?} inertia {:?} (inertia off by {inertia_error:.1e})",
            shape.centre.as_slice(),
            shape.inertia.as_slice(),
            link.centre.as_slice(),
            link.inertia.as_slice()
        )
    })
}

/// One line per link of `urdf` whose visual is missing, unreadable or not the solid of its physics.
fn visual_problems(urdf: &str) -> (usize, Vec<String>) {
    let doc = roxmltree::Document::parse(urdf).expect("well-formed XML");
    let robot = doc.root_element();
    let defined: Vec<&str> =
        robot.children().filter(|n| n.has_tag_name("material")).filter_map(|n| n.attribute("name")).collect();
    let mut checked = 0;
    let mut problems = Vec::new();
    for link in robot.children().filter(|n| n.has_tag_name("link")) {
        let name = link.attribute("name").unwrap_or("?");
        let Some((mass, physics)) = inertial(link).filter(|(mass, _)| *mass > 0.0) else { continue };
        let visuals: Vec<_> = link.children().filter(|n| n.has_tag_name("visual")).collect();
        let [visual] = visuals.as_slice() else {
            problems.push(format!("link '{name}' has {} <visual> elements, one is wanted", visuals.len()));
            continue;
        };
        checked += 1;
        match shape_properties(*visual, mass) {
            Ok(shape) => problems.extend(mismatch(&physics, &shape).map(|why| format!("link '{name}': {why}"))),
            Err(why) => problems.push(format!("link '{name}': {why}")),
        }
        let material = child(*visual, "material").and_then(|m| m.attribute("name"));
        if !material.is_some_and(|m| defined.contains(&m)) {
            problems.push(format!("link '{name}': material {material:?} is not one of the file's {defined:?}"));
        }
    }
    (checked, problems)
}

#[test]
fn every_massive_link_of_the_space_arm_is_drawn_as_the_solid_of_its_mass_properties() {
    let text = std::fs::read_to_string(common::space_arm_path()).expect("models/space_arm.urdf exists");
    let (checked, problems) = visual_problems(&text);
    assert!(problems.is_empty(), "visuals that do not match the physics:\n  {}", problems.join("\n  "));
    assert_eq!(checked, 7, "the base and six links");
}

#[test]
fn the_check_sees_a_boom_drawn_too_thin_unrotated_or_missing() {
    let link = |visual: &str| {
        format!(
            r#"<robot name="t"><material name="m"><color rgba="1 1 1 1"/></material>
            <link name="boom"><inertial><origin xyz="0.9 0 0"/><mass value="6.5"/>
            <inertia ixx="0.008125" ixy="0" ixz="0" iyy="1.7590625" iyz="0" izz="1.7590625"/></inertial>
            {visual}</link></robot>"#
        )
    };
    let boom = |radius: &str, rpy: &str| {
        format!(
            r#"<visual><origin xyz="0.9 0 0" rpy="{rpy}"/><geometry><cylinder radius="{radius}" length="1.8"/></geometry>
            <material name="m"/></visual>"#
        )
    };
    assert_eq!(visual_problems(&link(&boom("0.05", "0 1.5707963267948966 0"))), (1, vec![]));
    for wrong in [boom("0.08", "0 1.5707963267948966 0"), boom("0.05", "0 0 0")] {
        let (_, problems) = visual_problems(&link(&wrong));
        assert!(problems.len() == 1 && problems[0].contains("inertia off by"), "{wrong}: {problems:?}");
    }
    assert_eq!(visual_problems(&link("")).1, ["link 'boom' has 0 <visual> elements, one is wanted"]);
}
