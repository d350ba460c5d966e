<?xml version="1.0"?>
<!--
  The system of rotated_frame.urdf, written with joint_1's frame left unrotated and its axis skewed:
  with R = rpy(0.3, -0.7, 1.1), the axis is R z, link_1's centre of mass R (0.4, -0.1, 0.25) with its
  inertia axes rotated by R, and joint_2's origin R (0.8, 0.1, -0.2) with rpy (0.3, -0.7, 1.1).
  (Numbers computed in double precision and printed with 17 significant digits.)
-->
<robot name="skewed_axis">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="50.0"/>
      <inertia ixx="5.0" ixy="0" ixz="0" iyy="6.0" iyz="0" izz="7.0"/>
    </inertial>
  </link>
  <joint name="joint_1" type="revolute">
    <parent link="base"/>
    <child link="link_1"/>
    <origin xyz="0.1 0.2 0.3" rpy="0 0 0"/>
    <axis xyz="-0.01579352911863996 -0.6825356334181358 0.7306816499355124"/>
    <limit lower="-3" upper="3" effort="100" velocity="10"/>
    <dynamics damping="0" friction="0" armature="0.7"/>
  </joint>
  <link name="link_1">
    <inertial>
      <origin xyz="0.22859922183354933 0.07565234093411602 0.41775485525399225" rpy="0.3 -0.7 1.1"/>
      <mass value="3.0"/>
      <inertia ixx="0.2" ixy="0.01" ixz="0.0" iyy="0.3" iyz="0.02" izz="0.25"/>
    </inertial>
  </link>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.18692644129639743 0.7081804613070848 0.3918404519280126" rpy="0.3 -0.7 1.1"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="10"/>
    <dynamics damping="0" friction="0" armature="0.4"/>
  </joint>
  <link name="link_2">
    <inertial>
      <origin xyz="0.3 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/>
    </inertial>
  </link>
</robot>
