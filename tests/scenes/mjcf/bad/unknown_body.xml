<mujoco>
  <worldbody>
    <body name="a">
      <joint type="hinge"/>
      <inertial mass="1" diaginertia="1 1 1"/>
    </body>
  </worldbody>
  <equality>
    <connect body1="a" body2="b" anchor="0 0 1"/>
  </equality>
</mujoco>
