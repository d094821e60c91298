<mujoco>
<compiler eulerseq="zyX" inertiafromgeom="auto"/>
<worldbody>
<geom type="plane" size="1 1 1"/>
<body pos="0 0 1" euler="10 20 30"><freejoint/><geom type="box" size="0.1 0.2 0.3"/>
<body pos="0 0 -0.5" axisangle="1 0 0 30"><joint type="ball" pos="0 0 0.2"/><geom type="capsule" size="0.05" fromto="0 0 0 0 0 -0.4"/><geom type="sphere" size="0.1" pos="0 0 -0.4"/>
<body zaxis="1 0 0"><joint type="slide" axis="0 1 0"/><geom type="cylinder" size="0.05 0.1" mass="0.3"/></body>
<body xyaxes="0 1 0 -1 0 0"><geom type="ellipsoid" size="0.1 0.2 0.05"/></body>
</body></body>
</worldbody>
<equality><weld body1="body_3" body2="body_4"/><connect body1="body_2" anchor="0 0 -0.4" body2="body_3"/></equality>
<keyframe><key qpos="0 0 1 1 0 0 0 1 0 0 0 0.01" qvel="0 0 0 0 0 1 0 0 0 0.1"/></keyframe>
</mujoco>
