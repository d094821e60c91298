<mujoco>
  <equality>
    <connect body1="rocker" body2="world" anchor="0 0 -4"/>
  </equality>
</mujoco>
