<mujoco>
  <include file="nothing.xml"/>
</mujoco>
