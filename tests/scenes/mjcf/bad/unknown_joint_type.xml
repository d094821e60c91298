<mujoco>
  <worldbody>
    <body name="a">
      <joint type="revolute"/>
      <inertial mass="1" diaginertia="1 1 1"/>
    </body>
  </worldbody>
</mujoco>
