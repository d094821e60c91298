<mujoco>
  <include file="include_sub/part.xml"/>
</mujoco>
