<mujoco>
  <worldbody>
    <body name="a"><include file="include_body.xml"/><inertial mass="1" diaginertia="1 1 1"/></body>
    <body name="b"><include file="include_body.xml"/><inertial mass="1" diaginertia="1 1 1"/></body>
  </worldbody>
</mujoco>
