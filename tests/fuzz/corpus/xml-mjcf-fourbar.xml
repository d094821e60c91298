<mujoco model="four-bar">
<compiler angle="radian"/>
<option gravity="0 0 -9.81" timestep="0.01"/>
<worldbody>
<body name="crank"><joint name="pinA" axis="0 1 0"/><inertial pos="0 0 0.5" mass="1" diaginertia="0.0834 0.0834 0.0001"/>
<body name="coupler" pos="0 0 1"><joint name="pinB" axis="0 1 0"/><inertial pos="1.5 0 2" quat="0.9486832980505138 0 0.31622776601683794 0" mass="2" diaginertia="4 4 0.01"/>
<body name="rocker" pos="3 0 4"><joint name="pinC" axis="0 1 0"/><inertial pos="0 0 -2" mass="1.5" diaginertia="2 2 0.01"/>
</body></body></body>
</worldbody>
<equality><connect body1="rocker" body2="world" anchor="0 0 -4"/></equality>
<keyframe><key qpos="0 0 0" qvel="1 -1 0.25"/></keyframe>
</mujoco>
