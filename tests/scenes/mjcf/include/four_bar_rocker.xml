<mujoco>
  <body name="rocker" pos="3 0 4">
    <joint name="pinC" axis="0 1 0" damping="0"/>
    <inertial pos="0 0 -2" mass="1.5" diaginertia="2 2 0.01"/>
  </body>
</mujoco>
