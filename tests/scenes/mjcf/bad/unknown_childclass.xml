<mujoco>
  <worldbody>
    <body name="a" childclass="arm">
      <joint/>
      <inertial mass="1" diaginertia="1 1 1"/>
    </body>
  </worldbody>
</mujoco>
