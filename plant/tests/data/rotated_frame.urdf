<?xml version="1.0"?>
<!--
  Two links on a floating base; joint_1's frame is rotated by rpy (0.3, -0.7, 1.1) and its axis is z.
  skewed_axis.urdf is the same physical system written with an unrotated joint_1 frame and the skewed
  axis R z = (-0.0158, -0.6825, 0.7307); the plant must give both the same dynamics.
-->
<robot name="rotated_frame">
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
    <origin xyz="0.1 0.2 0.3" rpy="0.3 -0.7 1.1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="100" velocity="10"/>
    <dynamics damping="0" friction="0" armature="0.7"/>
  </joint>
  <link name="link_1">
    <inertial>
      <origin xyz="0.4 -0.1 0.25" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.2" ixy="0.01" ixz="0.0" iyy="0.3" iyz="0.02" izz="0.25"/>
    </inertial>
  </link>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.8 0.1 -0.2" rpy="0 0 0"/>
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
