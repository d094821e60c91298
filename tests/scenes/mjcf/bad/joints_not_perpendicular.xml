<mujoco>
  <worldbody>
    <body name="arm">
      <joint axis="0 1 0"/>
      <joint axis="0 1 1"/>
      <inertial mass="1" diaginertia="1 1 1"/>
    </body>
  </worldbody>
</mujoco>
