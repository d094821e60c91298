<mujoco>
  <worldbody>
    <body name="arm">
      <joint type="hinge" axis="0 1 0"/>
      <joint type="ball"/>
      <inertial mass="1" diaginertia="1 1 1"/>
    </body>
  </worldbody>
</mujoco>
