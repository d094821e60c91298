<mujoco>
  <joint axis="0 1 0" pos="0 0 x"/>
</mujoco>
