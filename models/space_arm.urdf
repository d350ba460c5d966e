<?xml version="1.0"?>
<!--
  The paper's 6-DoF arm on its free-floating spacecraft base (section 4 of the paper):
  base 200 kg, inertia diag(30, 30, 30) kg m^2; links m1 = m4 = m5 = m6 = 1.2 kg, m2 = m3 = 6.5 kg;
  l1 = l4 = l5 = l6 = 0.2 m, l2 = l3 = 1.8 m.

  Everything else the paper leaves open is chosen here, each with its reason:

  * Frames. Base frame at the base's centre of mass. Each link frame sits on its joint; at q = 0 the
    arm stands on the base's +z face and then reaches out along +x, stretched straight.
  * Mount point (0, 0, 0.5) m: a uniform cube of 200 kg with I = 30 kg m^2 has side sqrt(6 I / m) = 0.95 m,
    so its +z face is at ~0.47 m; the shoulder sits just on it.
  * Joint axes (an anthropomorphic arm: yaw, pitch, pitch, roll, pitch, roll):
      joint_1  z  shoulder yaw about the mount normal (link 1 is a 0.2 m column along z);
      joint_2  y  shoulder pitch;   joint_3  y  elbow pitch  (links 2, 3: the 1.8 m booms, along x);
      joint_4  x  wrist roll;       joint_5  y  wrist pitch; joint_6  x  wrist roll (0.2 m links along x).
    This is the usual layout of space arms (SSRMS, ERA, JEMRMS minus the redundant joint). The controller
    works in joint space, so the kinematic singularities of the stretched pose (elbow straight, joints 4
    and 6 aligned at q5 = 0) do not matter to it; the joint-space mass matrix is positive definite at
    every q.
  * Link inertias: solid cylinders of the link's length along the link, centre of mass at mid-length.
    Booms (links 2, 3): radius 0.05 m, so I_axial = m r^2 / 2 = 0.008125 and
    I_transverse = m (3 r^2 + l^2) / 12 = 1.7590625 kg m^2.
    Short links (1, 4, 5, 6): radius 0.04 m, so I_axial = 0.00096 and I_transverse = 0.00448 kg m^2.
  * Joint type: continuous. The simulator has no joint stops, and a revolute joint with limits would
    suggest it does.
  * Armature 10 kg m^2 per joint, written as the armature attribute of <dynamics> (an extension read by
    the plant crate; other URDF parsers ignore the attribute). It is the reflected rotor inertia of a
    geared joint: e.g. a 1e-4 kg m^2 rotor behind a 316:1 gear reflects 1e-4 * 316^2 = 10 kg m^2;
    space-arm gears are 100:1 to 2000:1. It also decides whether the paper's controller can work at
    1 kHz: near steady state the law acts on x as a gain c ~ k (4 / (1 + delta))^2 / alpha_x^2
    = 1.1e4 N m s/rad (k = 25, alpha_x^T = 0.1), and a loop sampled every h = 1 ms needs at least
    c h / I_joint < 2, i.e. I_joint > 5.54 kg m^2. Without armature the wrist joints (down to
    9.6e-4 kg m^2 about the last roll axis) leave their funnels within 32 to 45 ms. The rule is necessary, not sufficient (the velocity the
    law sees comes through the tracking differentiator, which lags): measured in lockstep, S1 holds
    cleanly with 10 kg m^2, and with 9 kg m^2 or less a 22-23 Hz oscillation of joint 5 grows until the
    torque limit caps it. Derivation and measurements: docs/model-and-limits.md, sections
    "Sampled-data limit" and "Armature check".
  * No damping or friction: the paper's plant has none. <dynamics> still says damping="0" friction="0",
    because urdfdom (the parser of ROS, RViz, MoveIt and Pinocchio) refuses a <dynamics> element with
    neither attribute, and with it the whole file; the plant's loader applies the same rule.
  * Visuals: each link is drawn as the solid its inertia was computed from, so the picture is the
    physics: the base a cube of side sqrt(6 I / m) = 0.9487 m (200 kg, I = 30 kg m^2), the booms
    cylinders of r = 0.05 m and 1.8 m, the short links cylinders of r = 0.04 m and 0.2 m, each centred
    on its link's centre of mass and laid along the link (a URDF cylinder runs along its own z, so the
    links along x turn it by pitch pi/2). plant/tests/urdfdom_compatibility.rs checks that every shape
    reproduces its link's mass properties. Visuals and materials are ignored by the simulator.
  * tool0: a massless frame at the end of link 6 (fixed joint), for end-effector poses; the plant merges
    it into link 6 and it changes nothing in the dynamics.
-->
<robot name="space_arm">

  <material name="hull"><color rgba="0.80 0.68 0.35 1.0"/></material>
  <material name="boom"><color rgba="0.92 0.92 0.90 1.0"/></material>
  <material name="wrist"><color rgba="0.30 0.33 0.38 1.0"/></material>

  <link name="base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="200.0"/>
      <inertia ixx="30.0" ixy="0" ixz="0" iyy="30.0" iyz="0" izz="30.0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.9487 0.9487 0.9487"/></geometry>
      <material name="hull"/>
    </visual>
  </link>

  <!-- Shoulder yaw: about the mount normal z. -->
  <joint name="joint_1" type="continuous">
    <parent link="base"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0" friction="0" armature="10.0"/>
  </joint>

  <!-- Link 1: 0.2 m column along z, 1.2 kg, r = 0.04 m. -->
  <link name="link_1">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00448" ixy="0" ixz="0" iyy="0.00448" iyz="0" izz="0.00096"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.2"/></geometry>
      <material name="wrist"/>
    </visual>
  </link>

  <!-- Shoulder pitch: about y, at the top of link 1. -->
  <joint name="joint_2" type="continuous">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0" friction="0" armature="10.0"/>
  </joint>

  <!-- Link 2: 1.8 m boom along x, 6.5 kg, r = 0.05 m. -->
  <link name="link_2">
    <inertial>
      <origin xyz="0.9 0 0" rpy="0 0 0"/>
      <mass value="6.5"/>
      <inertia ixx="0.008125" ixy="0" ixz="0" iyy="1.7590625" iyz="0" izz="1.7590625"/>
    </inertial>
    <visual>
      <origin xyz="0.9 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.05" length="1.8"/></geometry>
      <material name="boom"/>
    </visual>
  </link>

  <!-- Elbow pitch: about y, at the end of link 2. -->
  <joint name="joint_3" type="continuous">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="1.8 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0" friction="0" armature="10.0"/>
  </joint>

  <!-- Link 3: 1.8 m boom along x, 6.5 kg, r = 0.05 m. -->
  <link name="link_3">
    <inertial>
      <origin xyz="0.9 0 0" rpy="0 0 0"/>
      <mass value="6.5"/>
      <inertia ixx="0.008125" ixy="0" ixz="0" iyy="1.7590625" iyz="0" izz="1.7590625"/>
    </inertial>
    <visual>
      <origin xyz="0.9 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.05" length="1.8"/></geometry>
      <material name="boom"/>
    </visual>
  </link>

  <!-- Wrist roll: about x (the forearm's axis), at the end of link 3. -->
  <joint name="joint_4" type="continuous">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="1.8 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <dynamics damping="0" friction="0" armature="10.0"/>
  </joint>

  <!-- Link 4: 0.2 m along x, 1.2 kg, r = 0.04 m. -->
  <link name="link_4">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00096" ixy="0" ixz="0" iyy="0.00448" iyz="0" izz="0.00448"/>
    </inertial>
    <visual>
      <origin xyz="0.1 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.04" length="0.2"/></geometry>
      <material name="wrist"/>
    </visual>
  </link>

  <!-- Wrist pitch: about y. -->
  <joint name="joint_5" type="continuous">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0" friction="0" armature="10.0"/>
  </joint>

  <!-- Link 5: 0.2 m along x, 1.2 kg, r = 0.04 m. -->
  <link name="link_5">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00096" ixy="0" ixz="0" iyy="0.00448" iyz="0" izz="0.00448"/>
    </inertial>
    <visual>
      <origin xyz="0.1 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.04" length="0.2"/></geometry>
      <material name="wrist"/>
    </visual>
  </link>

  <!-- Wrist roll: about x. -->
  <joint name="joint_6" type="continuous">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <dynamics damping="0" friction="0" armature="10.0"/>
  </joint>

  <!-- Link 6: 0.2 m along x, 1.2 kg, r = 0.04 m. -->
  <link name="link_6">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00096" ixy="0" ixz="0" iyy="0.00448" iyz="0" izz="0.00448"/>
    </inertial>
    <visual>
      <origin xyz="0.1 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.04" length="0.2"/></geometry>
      <material name="wrist"/>
    </visual>
  </link>

  <!-- End-effector frame: massless, fixed at the tip of link 6. -->
  <joint name="tool0_joint" type="fixed">
    <parent link="link_6"/>
    <child link="tool0"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool0"/>

</robot>
