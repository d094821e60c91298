<mujoco>
  <worldbody><body name="a"><inertial mass="1" diaginertia="1 1 1"/></body></worldbody>
  <include file="include_cycle.xml"/>
</mujoco>
