//! URDF → [`ArmModel`]: parse with urdf-rs, merge fixed joints, check the chain, read the armature.
//!
//! A leaf module: it builds the types of [`crate::model`] and adds the loading methods to
//! [`ModelLoader`] and [`ArmModel`]; nothing else in the crate imports from it. The rules a URDF must
//! follow are listed on [`ModelLoader::load_str`], where users of the crate see them.

use std::collections::HashMap;
use std::path::Path;

use urdf_rs::JointType;

use crate::error::ModelLoadError;
use crate::kinematics::Pose;
use crate::math::{Matrix3, Matrix6, Vector3, rigid_body_inertia, rpy_matrix};
use crate::model::limits::{
    MAX_ABS_ANGLE_RAD, MAX_ABS_AXIS_COMPONENT, MAX_ABS_POSITION_M, MAX_ARMATURE_KG_M2, MAX_INERTIA_KG_M2, MAX_MASS_KG,
    MAX_URDF_FILE_BYTES, MIN_MASS_KG,
};
use crate::model::{ArmModel, BaseKind, JointBody, LinkFrame, ModelLoader};
use scenario_file::{BoundedReadError, read_bounded_file};

/// The allowed range of a link's mass, in messages.
const MASS_ALLOWED: &str = "1e-6 to 1e6 kg (0 only for a massless frame fixed to another link)";
/// The allowed range of a body's mass (the links fixed together), in messages.
const BODY_MASS_ALLOWED: &str = "1e-6 to 1e6 kg for the links fixed together into one body";
/// The allowed range of a position component, in messages.
const POSITION_ALLOWED: &str = "|x| <= 1e3 m";
/// The allowed range of a roll, pitch or yaw angle, in messages.
const ANGLE_ALLOWED: &str = "|angle| <= 100 rad";

/// Mass properties of one link in its own frame, after validation.
struct LinkMass {
    mass: f64,
    com: Vector3,
    inertia_com: Matrix3,
}

/// A moving joint found while walking the chain, in the parent body's frame.
struct MovingJoint {
    name: String,
    child: usize,
    parent_rot: Matrix3,
    origin: Vector3,
    axis: Vector3,
}

impl ModelLoader {
    /// Reads and loads a URDF file; see [`load_str`](Self::load_str) for the rules.
    pub fn load_file<const N: usize>(&self, path: impl AsRef<Path>) -> Result<ArmModel<N>, ModelLoadError> {
        let path = path.as_ref();
        let text = read_bounded_file(path, MAX_URDF_FILE_BYTES).map_err(|e| ModelLoadError::FileRead {
            path: path.display().to_string(),
            reason: match e {
                BoundedReadError::Io(reason) => reason,
                BoundedReadError::NotARegularFile(kind) => format!(
                    "it is {kind}, not a regular file; allowed: a regular file of at most {MAX_URDF_FILE_BYTES} bytes \
                     (16 MiB)"
                ),
                BoundedReadError::TooLarge(size) => {
                    format!("it is {size} bytes; allowed: at most {MAX_URDF_FILE_BYTES} bytes (16 MiB)")
                }
            },
        })?;
        self.load_str(&text)
    }

    /// Loads a URDF given as text.
    ///
    /// Rules (each broken rule is one [`ModelLoadError`] variant):
    /// - exactly one root link; every other link is the child of exactly one joint; all links reachable;
    /// - joint types `revolute` and `continuous` (both move; limits are ignored: the simulator has no
    ///   joint stops) and `fixed` (merged into the parent body); any other type is refused; `<mimic>` is
    ///   refused;
    /// - after merging, each body has at most one moving child joint (a serial chain), and there are
    ///   exactly `N` moving joints;
    /// - a moving joint's axis has length > 1e-9 (it is normalised; any direction is allowed);
    /// - every link's mass is ≥ 0; a link with mass > 0 has a positive-definite inertia tensor; a link
    ///   with mass 0 must have zero inertia (a massless frame) and is allowed only where another link of
    ///   the same body carries mass (or as the root of a fixed-base model);
    /// - physical values within plausible ranges ([`crate::model::limits`], each refused as
    ///   [`ModelLoadError::OutOfRange`] naming the element, the quantity, the value and the range):
    ///   masses of links and of bodies (links fixed together, the base included) from 1e-6 to 1e6 kg
    ///   (or 0 for a massless frame), inertia moments (`ixx`, `iyy`, `izz`) from 0 to 1e6 kg m² and
    ///   products (`ixy`, `ixz`, `iyz`) within ±1e6 kg m², positions (joint origins, centres of mass)
    ///   within ±1e3 m per component, roll/pitch/yaw within ±100 rad, axis components within ±1e3
    ///   (before normalisation), armature from 0 to 1e6 kg m²;
    /// - a file (for [`load_file`](Self::load_file)) that is a regular file of at most 16 MiB, refused
    ///   before reading otherwise;
    /// - every `<dynamics>` element has a `damping` or a `friction` attribute (or both), as urdfdom, the
    ///   parser of ROS, RViz, MoveIt and Pinocchio, demands: a file those tools refuse is refused here
    ///   too ([`ModelLoadError::UrdfParse`] naming the joint);
    /// - all numbers finite.
    ///
    /// **Armature extension.** urdf-rs keeps `<dynamics damping friction>` only, so the loader reads
    /// one more attribute from the same XML: `<dynamics damping="0" friction="0" armature="10.0"/>`, the
    /// reflected rotor inertia in kg m² added to that joint's diagonal of the mass matrix (the name
    /// follows MuJoCo's and Pinocchio's `armature`). Absent means 0. Parsers that do not know the
    /// attribute (urdfdom, Pinocchio, urdf-rs) ignore it, so the file stays a valid URDF. It is ignored
    /// on fixed joints. Damping and friction themselves are not modelled (the paper's plant has none).
    pub fn load_str<const N: usize>(&self, urdf: &str) -> Result<ArmModel<N>, ModelLoadError> {
        let robot = urdf_rs::read_from_string(urdf).map_err(|e| ModelLoadError::UrdfParse { reason: e.to_string() })?;
        let armature = read_joint_dynamics(urdf)?;
        build_model(&robot, &armature, self.base)
    }
}

impl<const N: usize> ArmModel<N> {
    /// Loads a floating-base model from a URDF file (armature read from `<dynamics armature="…"/>`).
    ///
    /// Shorthand for `ModelLoader::new().load_file(path)`; see [`ModelLoader::load_str`] for the rules.
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Self, ModelLoadError> {
        ModelLoader::new().load_file(path)
    }
}

/// Checks every joint's `<dynamics>` elements against urdfdom's rule (a `damping` or a `friction`
/// attribute), and returns the `armature` text of every joint that has one.
fn read_joint_dynamics(urdf: &str) -> Result<HashMap<String, String>, ModelLoadError> {
    let doc = roxmltree::Document::parse(urdf).map_err(|e| ModelLoadError::UrdfParse { reason: e.to_string() })?;
    let mut armature = HashMap::new();
    for joint in doc.root_element().children().filter(|n| n.has_tag_name("joint")) {
        let Some(name) = joint.attribute("name") else {
            continue;
        };
        for dynamics in joint.children().filter(|n| n.has_tag_name("dynamics")) {
            if dynamics.attribute("damping").is_none() && dynamics.attribute("friction").is_none() {
                return Err(ModelLoadError::UrdfParse {
                    reason: format!(
                        "joint '{name}' has a <dynamics> element with neither damping nor friction, which \
                         urdfdom (ROS, RViz, MoveIt, Pinocchio) refuses; allowed: damping=\"…\", friction=\"…\" \
                         or both beside the armature, e.g. <dynamics damping=\"0\" friction=\"0\" armature=\"10\"/>"
                    ),
                });
            }
            // The first armature counts, as urdfdom reads only a joint's first <dynamics>.
            if let Some(value) = dynamics.attribute("armature") {
                armature.entry(name.to_owned()).or_insert_with(|| value.to_owned());
            }
        }
    }
    Ok(armature)
}

fn finite3(v: &[f64; 3]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Checks `lo ≤ value ≤ hi`, naming `element`'s `field` and the `allowed` range otherwise.
fn in_range(element: &str, field: &str, value: f64, lo: f64, hi: f64, allowed: &str) -> Result<(), ModelLoadError> {
    if (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(ModelLoadError::OutOfRange {
            element: element.to_owned(),
            field: field.to_owned(),
            value,
            allowed: allowed.to_owned(),
        })
    }
}

/// Checks each component of a position (`prefix x`, `prefix y`, `prefix z`) against ±1e3 m.
fn position_in_range(element: &str, prefix: &str, xyz: &[f64; 3]) -> Result<(), ModelLoadError> {
    for (name, &v) in ["x", "y", "z"].iter().zip(xyz) {
        let field = format!("{prefix} {name}");
        in_range(element, &field, v, -MAX_ABS_POSITION_M, MAX_ABS_POSITION_M, POSITION_ALLOWED)?;
    }
    Ok(())
}

/// Checks each angle of an `rpy` (`prefix roll`, `prefix pitch`, `prefix yaw`) against ±100 rad.
fn angles_in_range(element: &str, prefix: &str, rpy: &[f64; 3]) -> Result<(), ModelLoadError> {
    for (name, &v) in ["roll", "pitch", "yaw"].iter().zip(rpy) {
        let field = format!("{prefix} {name}");
        in_range(element, &field, v, -MAX_ABS_ANGLE_RAD, MAX_ABS_ANGLE_RAD, ANGLE_ALLOWED)?;
    }
    Ok(())
}

/// Checks one link's mass properties: finite, mass ≥ 0, a PD tensor when massive, none when massless.
fn validate_mass_properties(name: &str, mass: f64, com: &Vector3, inertia_com: &Matrix3) -> Result<(), ModelLoadError> {
    let element = || format!("link '{name}'");
    if !mass.is_finite() {
        return Err(ModelLoadError::NonFinite { element: element(), field: "mass" });
    }
    if !com.iter().all(|v| v.is_finite()) {
        return Err(ModelLoadError::NonFinite { element: element(), field: "inertial origin" });
    }
    if !inertia_com.iter().all(|v| v.is_finite()) {
        return Err(ModelLoadError::NonFinite { element: element(), field: "inertia" });
    }
    if mass < 0.0 || (mass == 0.0 && inertia_com.norm() != 0.0) {
        return Err(ModelLoadError::NonPositiveMass { link: name.to_owned(), mass });
    }
    let element = element();
    if mass > 0.0 {
        in_range(&element, "mass", mass, MIN_MASS_KG, MAX_MASS_KG, MASS_ALLOWED)?;
    }
    position_in_range(&element, "inertial origin", &[com.x, com.y, com.z])?;
    for (field, (r, c)) in [("inertia ixx", (0, 0)), ("inertia iyy", (1, 1)), ("inertia izz", (2, 2))] {
        in_range(&element, field, inertia_com[(r, c)], 0.0, MAX_INERTIA_KG_M2, "0 to 1e6 kg m^2")?;
    }
    for (field, (r, c)) in [("inertia ixy", (0, 1)), ("inertia ixz", (0, 2)), ("inertia iyz", (1, 2))] {
        let value = inertia_com[(r, c)];
        in_range(&element, field, value, -MAX_INERTIA_KG_M2, MAX_INERTIA_KG_M2, "-1e6 to 1e6 kg m^2")?;
    }
    if mass > 0.0 {
        let sym = (inertia_com + inertia_com.transpose()) * 0.5;
        let min_eigenvalue = sym.symmetric_eigenvalues().min();
        if min_eigenvalue.is_nan() || min_eigenvalue <= 0.0 {
            return Err(ModelLoadError::InertiaNotPositiveDefinite { link: name.to_owned(), min_eigenvalue });
        }
    }
    Ok(())
}

/// Mass properties of a URDF link in the link frame: `c` = inertial origin, `Ī_c = R I Rᵀ`.
fn link_mass(link: &urdf_rs::Link) -> Result<LinkMass, ModelLoadError> {
    let inertial = &link.inertial;
    let element = || format!("link '{}'", link.name);
    if !finite3(&inertial.origin.xyz) || !finite3(&inertial.origin.rpy) {
        return Err(ModelLoadError::NonFinite { element: element(), field: "inertial origin" });
    }
    angles_in_range(&element(), "inertial origin", &inertial.origin.rpy.0)?;
    let i = &inertial.inertia;
    let tensor = Matrix3::new(
        i.ixx, i.ixy, i.ixz, //
        i.ixy, i.iyy, i.iyz, //
        i.ixz, i.iyz, i.izz,
    );
    let rot = rpy_matrix(&Vector3::from(inertial.origin.rpy.0));
    let inertia_com = rot * tensor * rot.transpose();
    let com = Vector3::from(inertial.origin.xyz.0);
    let mass = inertial.mass.value;
    // The tensor is checked in its own axes; the rotation cannot make it definite or indefinite.
    validate_mass_properties(&link.name, mass, &com, &tensor)?;
    Ok(LinkMass { mass, com, inertia_com })
}

/// Builds the model from a parsed robot; see [`ModelLoader::load_str`] for the rules. Each step
/// below refuses what it checks, in this order, so that a file breaking several rules is always
/// refused for the same one.
fn build_model<const N: usize>(
    robot: &urdf_rs::Robot,
    armature: &HashMap<String, String>,
    base_kind: BaseKind,
) -> Result<ArmModel<N>, ModelLoadError> {
    let link_index = index_links(robot)?;
    let masses = robot.links.iter().map(link_mass).collect::<Result<Vec<_>, _>>()?;
    let tree = connect_joints(robot, &link_index)?;
    let root = single_root(robot, &tree.parent_joint)?;
    let chain = walk_bodies(robot, &link_index, &tree.child_joints, &masses, root)?;
    check_all_reachable(robot, &chain.visited, root)?;
    if chain.moving.len() != N {
        return Err(ModelLoadError::JointCountMismatch {
            expected: N,
            found: chain.moving.len(),
            joints: chain.moving.iter().map(|j| j.name.as_str()).collect::<Vec<_>>().join(", "),
        });
    }
    check_body_masses(robot, &chain.bodies, base_kind)?;
    let joints = joint_bodies::<N>(&chain, armature)?;
    let base_inertia = chain.bodies[0].1;
    Ok(ArmModel::from_parts(
        robot.name.clone(),
        robot.links[root].name.clone(),
        chain.moving.into_iter().map(|j| j.name).collect(),
        base_kind,
        base_inertia,
        joints,
        chain.frames,
    ))
}

/// Index of every link by name: at least one link, no name defined twice.
fn index_links(robot: &urdf_rs::Robot) -> Result<HashMap<&str, usize>, ModelLoadError> {
    if robot.links.is_empty() {
        return Err(ModelLoadError::NoLinks);
    }
    let mut link_index = HashMap::new();
    for (i, link) in robot.links.iter().enumerate() {
        if link_index.insert(link.name.as_str(), i).is_some() {
            return Err(ModelLoadError::UrdfParse { reason: format!("link name '{}' is defined twice", link.name) });
        }
    }
    Ok(link_index)
}

/// How the joints connect the links.
struct LinkTree {
    /// The joint each link is the child of, if any.
    parent_joint: Vec<Option<usize>>,
    /// The joints each link is the parent of.
    child_joints: Vec<Vec<usize>>,
}

/// Checks every joint (unique name, allowed type, no mimic, origin in range, known links) and
/// connects the links: each is the child of at most one joint.
fn connect_joints(robot: &urdf_rs::Robot, link_index: &HashMap<&str, usize>) -> Result<LinkTree, ModelLoadError> {
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut child_joints: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    let mut joint_names = HashMap::new();
    for (j, joint) in robot.joints.iter().enumerate() {
        if joint_names.insert(joint.name.as_str(), j).is_some() {
            return Err(ModelLoadError::UrdfParse { reason: format!("joint name '{}' is used twice", joint.name) });
        }
        check_joint(joint)?;
        let lookup = |name: &str| {
            link_index
                .get(name)
                .copied()
                .ok_or_else(|| ModelLoadError::UnknownLink { joint: joint.name.clone(), link: name.to_owned() })
        };
        let parent = lookup(&joint.parent.link)?;
        let child = lookup(&joint.child.link)?;
        if let Some(previous) = parent_joint[child] {
            return Err(ModelLoadError::NotSerial {
                reason: format!(
                    "link '{}' is the child of two joints, '{}' and '{}'",
                    joint.child.link, robot.joints[previous].name, joint.name
                ),
            });
        }
        parent_joint[child] = Some(j);
        child_joints[parent].push(j);
    }
    Ok(LinkTree { parent_joint, child_joints })
}

/// One joint on its own: an allowed type, no `<mimic>`, a finite origin within range.
fn check_joint(joint: &urdf_rs::Joint) -> Result<(), ModelLoadError> {
    match joint.joint_type {
        JointType::Revolute | JointType::Continuous | JointType::Fixed => {}
        ref other => {
            return Err(ModelLoadError::UnsupportedJointType {
                joint: joint.name.clone(),
                joint_type: format!("{other:?}").to_lowercase(),
            });
        }
    }
    if joint.mimic.is_some() {
        return Err(ModelLoadError::MimicJoint { joint: joint.name.clone() });
    }
    if !finite3(&joint.origin.xyz) || !finite3(&joint.origin.rpy) {
        return Err(ModelLoadError::NonFinite { element: format!("joint '{}'", joint.name), field: "origin" });
    }
    let element = format!("joint '{}'", joint.name);
    position_in_range(&element, "origin", &joint.origin.xyz.0)?;
    angles_in_range(&element, "origin", &joint.origin.rpy.0)
}

/// The one link that is no joint's child.
fn single_root(robot: &urdf_rs::Robot, parent_joint: &[Option<usize>]) -> Result<usize, ModelLoadError> {
    let roots: Vec<usize> = (0..robot.links.len()).filter(|&l| parent_joint[l].is_none()).collect();
    if roots.len() != 1 {
        let names: Vec<&str> = roots.iter().map(|&l| robot.links[l].name.as_str()).collect();
        return Err(ModelLoadError::NotSerial {
            reason: if names.is_empty() {
                "every link is the child of a joint (a loop), so there is no root link".to_owned()
            } else {
                format!("{} root links ({})", names.len(), names.join(", "))
            },
        });
    }
    Ok(roots[0])
}

/// The serial chain found by [`walk_bodies`].
struct Chain {
    /// Links reached from the root.
    visited: Vec<bool>,
    /// Per body, from the base: its first link and its spatial inertia in its own frame.
    bodies: Vec<(usize, Matrix6)>,
    /// The moving joints, from the base out; joint `i` carries body `i + 1`.
    moving: Vec<MovingJoint>,
    /// Every link's frame in its body, in body order.
    frames: Vec<LinkFrame>,
}

/// Walks body by body from the root. Within a body, links hang on fixed joints; the walk keeps
/// each link's pose in the body frame and sums the links' spatial inertias there. Each body has
/// at most one moving child joint, which leads to the next body.
fn walk_bodies(
    robot: &urdf_rs::Robot,
    link_index: &HashMap<&str, usize>,
    child_joints: &[Vec<usize>],
    masses: &[LinkMass],
    root: usize,
) -> Result<Chain, ModelLoadError> {
    let mut visited = vec![false; robot.links.len()];
    let mut bodies: Vec<(usize, Matrix6)> = Vec::new();
    let mut moving: Vec<MovingJoint> = Vec::new();
    let mut frames: Vec<LinkFrame> = Vec::new();
    let mut body_root = root;
    loop {
        let mut inertia = Matrix6::zeros();
        let mut next: Option<MovingJoint> = None;
        // (link, rotation of link axes in body frame, link origin in body frame)
        let mut stack = vec![(body_root, Matrix3::identity(), Vector3::zeros())];
        while let Some((link, rot, pos)) = stack.pop() {
            visited[link] = true;
            frames.push(LinkFrame {
                name: robot.links[link].name.clone(),
                body: bodies.len(),
                pose_in_body: Pose { axes: rot, origin: pos },
            });
            let m = &masses[link];
            if m.mass > 0.0 {
                let com = pos + rot * m.com;
                let inertia_com = rot * m.inertia_com * rot.transpose();
                inertia += rigid_body_inertia(m.mass, &com, &inertia_com);
            }
            for &j in &child_joints[link] {
                let joint = &robot.joints[j];
                let child = link_index[joint.child.link.as_str()];
                let origin_rot = rot * rpy_matrix(&Vector3::from(joint.origin.rpy.0));
                let origin = pos + rot * Vector3::from(joint.origin.xyz.0);
                if joint.joint_type == JointType::Fixed {
                    stack.push((child, origin_rot, origin));
                    continue;
                }
                let found = moving_joint(joint, child, origin_rot, origin)?;
                if let Some(other) = &next {
                    return Err(ModelLoadError::NotSerial {
                        reason: format!(
                            "body of link '{}' has two moving child joints, '{}' and '{}'",
                            robot.links[body_root].name, other.name, joint.name
                        ),
                    });
                }
                next = Some(found);
            }
        }
        bodies.push((body_root, inertia));
        match next {
            Some(joint) => {
                body_root = joint.child;
                moving.push(joint);
            }
            None => return Ok(Chain { visited, bodies, moving, frames }),
        }
    }
}

/// A moving joint at `origin` with axes `parent_rot` in its parent body's frame: its axis
/// finite, within range and not of zero length (it is normalised).
fn moving_joint(
    joint: &urdf_rs::Joint,
    child: usize,
    parent_rot: Matrix3,
    origin: Vector3,
) -> Result<MovingJoint, ModelLoadError> {
    let axis = Vector3::from(joint.axis.xyz.0);
    if !axis.iter().all(|v| v.is_finite()) {
        return Err(ModelLoadError::NonFinite { element: format!("joint '{}'", joint.name), field: "axis" });
    }
    let element = format!("joint '{}'", joint.name);
    for (name, &v) in ["axis x", "axis y", "axis z"].iter().zip(axis.iter()) {
        let (lo, hi) = (-MAX_ABS_AXIS_COMPONENT, MAX_ABS_AXIS_COMPONENT);
        in_range(&element, name, v, lo, hi, "|x| <= 1e3 (a direction; it is normalised)")?;
    }
    let norm = axis.norm();
    if norm <= 1e-9 {
        return Err(ModelLoadError::ZeroLengthAxis { joint: joint.name.clone() });
    }
    Ok(MovingJoint { name: joint.name.clone(), child, parent_rot, origin, axis: axis / norm })
}

/// Every link is reached from the root.
fn check_all_reachable(robot: &urdf_rs::Robot, visited: &[bool], root: usize) -> Result<(), ModelLoadError> {
    let unreachable: Vec<&str> =
        (0..robot.links.len()).filter(|&l| !visited[l]).map(|l| robot.links[l].name.as_str()).collect();
    if unreachable.is_empty() {
        return Ok(());
    }
    Err(ModelLoadError::NotSerial {
        reason: format!("links not connected to the root '{}': {}", robot.links[root].name, unreachable.join(", ")),
    })
}

/// Bodies that move (and a floating base) carry mass; no body is heavier than the limit.
fn check_body_masses(
    robot: &urdf_rs::Robot,
    bodies: &[(usize, Matrix6)],
    base_kind: BaseKind,
) -> Result<(), ModelLoadError> {
    for (b, (first_link, inertia)) in bodies.iter().enumerate() {
        let needs_mass = b > 0 || base_kind == BaseKind::Floating;
        if needs_mass && inertia[(3, 3)] <= 0.0 {
            return Err(ModelLoadError::NonPositiveMass {
                link: robot.links[*first_link].name.clone(),
                mass: inertia[(3, 3)],
            });
        }
        if inertia[(3, 3)] > MAX_MASS_KG {
            let element = format!("body of link '{}'", robot.links[*first_link].name);
            in_range(&element, "mass", inertia[(3, 3)], MIN_MASS_KG, MAX_MASS_KG, BODY_MASS_ALLOWED)?;
        }
    }
    Ok(())
}

/// The chain's `N` moving joints with the bodies they carry and their armature (0 when absent;
/// refused unless a finite number from 0 to 1e6 kg m²).
fn joint_bodies<const N: usize>(
    chain: &Chain,
    armature: &HashMap<String, String>,
) -> Result<[JointBody; N], ModelLoadError> {
    let mut joints = [JointBody::new(Matrix3::identity(), Vector3::zeros(), Vector3::z(), Matrix6::zeros(), 0.0); N];
    for (i, joint) in chain.moving.iter().enumerate() {
        let armature = match armature.get(&joint.name) {
            None => 0.0,
            Some(text) => match text.trim().parse::<f64>() {
                Ok(a) if a.is_finite() && (0.0..=MAX_ARMATURE_KG_M2).contains(&a) => a,
                _ => {
                    return Err(ModelLoadError::InvalidArmature { joint: joint.name.clone(), value: text.clone() });
                }
            },
        };
        let inertia = chain.bodies[i + 1].1;
        joints[i] = JointBody::new(joint.parent_rot, joint.origin, joint.axis, inertia, armature);
    }
    Ok(joints)
}
