<mujoco>
  <default>
    <default><joint axis="0 1 0"/></default>
  </default>
  <worldbody>
    <body name="a"><joint/><inertial mass="1" diaginertia="1 1 1"/></body>
  </worldbody>
</mujoco>
