<!-- Several joints in one body, as MuJoCo composes them (in document order):
     two perpendicular hinges at one point (universal), a hinge and a slide
     along one axis (cylindrical; the hinge first, so MuJoCo's qpos is
     [theta, d] and the scene's [d, theta]), and slide x, slide z, hinge about
     -y = x cross z (planar). Three independent pendulums from the world.
     Hand-written equivalent scene: multi_joint.json (tests/mjcf.cmake). -->
<mujoco model="multi-joint">
  <compiler angle="radian"/>
  <option timestep="0.01"/>
  <worldbody>
    <body name="u" pos="0 0 2">
      <joint name="uz" axis="0 0 1"/>
      <joint name="ux" axis="1 0 0"/>
      <inertial pos="0.2 0 -0.5" mass="1" diaginertia="0.1 0.12 0.02"/>
    </body>
    <body name="cyl" pos="2 0 2">
      <joint type="hinge" axis="1 0 0" pos="0 0 0.1"/>
      <joint type="slide" axis="1 0 0"/>
      <inertial pos="0 0.1 -0.4" mass="2" diaginertia="0.2 0.2 0.05"/>
    </body>
    <body name="pl" pos="4 0 2">
      <joint name="px" type="slide" axis="1 0 0"/>
      <joint name="pz" type="slide" axis="0 0 1"/>
      <joint name="pr" axis="0 -1 0" pos="0.1 0 0"/>
      <inertial pos="0 0 -0.3" mass="1.5" diaginertia="0.1 0.1 0.1"/>
    </body>
  </worldbody>
  <keyframe>
    <key qpos="0.2 0.3  0.4 0.1  0.1 -0.2 0.5" qvel="1 -0.5  0.3 0.2  0 0.1 -1"/>
  </keyframe>
</mujoco>
