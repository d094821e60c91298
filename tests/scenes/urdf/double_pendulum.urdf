<?xml version="1.0"?>
<!-- A double pendulum hanging from the world: two rods on revolute joints
     about the world y axis, swinging in the x-z plane under -z gravity.
     Hand-written equivalent scene: double_pendulum.json (tests/urdf.cmake). -->
<robot name="double_pendulum" xmlns:kanesim="https://kanesim.invalid/urdf">
  <link name="world"/>
  <link name="upper">
    <inertial>
      <origin xyz="0 0 -0.5"/>
      <mass value="1"/>
      <inertia ixx="0.0834" ixy="0" ixz="0" iyy="0.0834" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <link name="lower">
    <!-- the rod's principal axes: its axis along the inertial frame's x, turned onto the link's z -->
    <inertial>
      <origin xyz="0 0 -0.5" rpy="0 1.5707963267948966 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.00005" ixy="0" ixz="0" iyy="0.0417" iyz="0" izz="0.0417"/>
    </inertial>
  </link>
  <joint name="shoulder" type="continuous">
    <parent link="world"/>
    <child link="upper"/>
    <origin xyz="0 0 2"/>
    <axis xyz="0 1 0"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/>
    <child link="lower"/>
    <origin xyz="0 0 -1"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="10"/>
  </joint>
  <kanesim:initial joint="shoulder" q0="0.5"/>
  <kanesim:initial joint="elbow" q0="-0.3" u0="0.2"/>
</robot>
