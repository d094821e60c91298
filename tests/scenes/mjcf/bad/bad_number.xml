<mujoco>
  <worldbody>
    <body name="a" pos="0 0 x">
      <inertial mass="1" diaginertia="1 1 1"/>
    </body>
  </worldbody>
</mujoco>
