<mujoco>
  <include file="include_cycle_part.xml"/>
</mujoco>
