<!-- four_bar.xml split over files with <include> (tests/mjcf.cmake,
     mjcf.include: both convert to the same scene): the world and the
     equality in include/four_bar_world.xml, which includes its rocker body
     from include/four_bar_rocker.xml (named relative to this file's
     directory, MuJoCo's rule) and the equality from four_bar_equality.xml
     (relative to the including file, kanesim's fallback). -->
<mujoco model="four-bar">
  <compiler angle="radian"/>
  <option gravity="0 0 -9.81" timestep="0.01"/>
  <include file="include/four_bar_world.xml"/>
  <keyframe>
    <key qpos="0 0 0" qvel="1 -1 0.25"/>
  </keyframe>
</mujoco>
