<?xml version="1.0"?>
<!-- Unsupported parts, each warned about once (tests/urdf.cmake: urdf.warnings). -->
<robot name="warnings" xmlns:kanesim="https://kanesim.invalid/urdf">
  <material name="red"><color rgba="1 0 0 1"/></material>
  <link name="world"/>
  <link name="arm">
    <visual><geometry><box size="1 0.1 0.1"/></geometry></visual>
    <collision><geometry><box size="1 0.1 0.1"/></geometry></collision>
    <inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="0.001" iyy="0.0834" izz="0.0834"/></inertial>
  </link>
  <joint name="pin" type="revolute">
    <parent link="world"/>
    <child link="arm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
    <dynamics damping="0.1"/>
    <safety_controller k_velocity="1"/>
  </joint>
  <transmission name="t"><type>transmission_interface/SimpleTransmission</type></transmission>
  <gazebo reference="arm"/>
  <kanesim:unknown/>
</robot>
