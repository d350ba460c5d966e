<?xml version="1.0"?>
<!--
  One uniform bar on a hinge, for the analytic tests (load it with a fixed base).
  Bar: 2 kg, 1 m long along -z from the hinge, radius 0.02 m, centre of mass 0.5 m below the hinge.
    about its centre: I_xx = I_yy = m (3 r^2 + l^2) / 12 = 2 (0.0012 + 1) / 12 = 0.16686666666666666 kg m^2,
                      I_zz = m r^2 / 2 = 0.0004 kg m^2.
  Hinge: about y through the world origin; armature 0.5 kg m^2.
  So the inertia about the hinge is I = I_yy + m d^2 = 0.16686666666666666 + 0.5 = 0.6668666666666667 kg m^2,
  and with the armature I + I_a = 1.1668666666666667 kg m^2.
  Without gravity, a constant torque tau gives theta(t) = tau t^2 / (2 (I + I_a)).
  With gravity g along -z it is a pendulum of small-oscillation period 2 pi sqrt((I + I_a) / (m g d)).
-->
<robot name="single_link">
  <link name="world"/>
  <joint name="hinge" type="continuous">
    <parent link="world"/>
    <child link="bar"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0" friction="0" armature="0.5"/>
  </joint>
  <link name="bar">
    <inertial>
      <origin xyz="0 0 -0.5" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.16686666666666666" ixy="0" ixz="0" iyy="0.16686666666666666" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
</robot>
