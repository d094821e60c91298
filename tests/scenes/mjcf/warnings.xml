<!-- Unsupported parts, each warned about once (tests/mjcf.cmake: mjcf.warnings). -->
<mujoco model="warnings">
  <size njmax="100"/>
  <visual><global offwidth="800"/></visual>
  <default><joint damping="1"/></default>
  <option gravity="0 0 -9.81" integrator="RK4"><flag contact="disable"/></option>
  <worldbody>
    <light pos="0 0 3"/>
    <body name="a" pos="0 0 1">
      <joint type="hinge" axis="0 1 0" range="-1 1" limited="true"/>
      <geom type="capsule" size="0.05" fromto="0 0 0 0.5 0 0" rgba="1 0 0 1"/>
      <site name="tip" pos="0.5 0 0"/>
    </body>
  </worldbody>
  <actuator><motor joint="a_joint0"/></actuator>
  <sensor><jointpos joint="a_joint0"/></sensor>
  <keyframe><key qpos="0.1"/><key qpos="0.2"/></keyframe>
</mujoco>
