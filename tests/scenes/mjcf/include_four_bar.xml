<!-- four_bar.xml split over files with <include> (tests/mjcf.cmake,
     mjcf.include: both convert to the same scene): the world in
     include/four_bar_world.xml, which includes its rocker body from
     include/four_bar_rocker.xml (relative to the including file). -->
<mujoco model="four-bar">
  <compiler angle="radian"/>
  <option gravity="0 0 -9.81" timestep="0.01"/>
  <include file="include/four_bar_world.xml"/>
  <equality>
    <connect body1="rocker" body2="world" anchor="0 0 -4"/>
  </equality>
  <keyframe>
    <key qpos="0 0 0" qvel="1 -1 0.25"/>
  </keyframe>
</mujoco>
