<!-- defaults.xml with every value the default classes give written out. -->
<mujoco model="defaults">
  <compiler angle="radian"/>
  <worldbody>
    <body name="a">
      <joint name="ja" axis="0 1 0"/>
      <geom type="capsule" size="0.05" density="500" fromto="0 0 0 0 0 -1"/>
      <body name="b" pos="0 0 -1">
        <joint name="jb" axis="0 1 0"/>
        <geom type="box" size="0.1 0.2 0.3" euler="0 0.3 0" density="500"/>
        <geom type="box" size="0.1 0.2 0.3" density="2000" pos="0 0 -0.5" quat="0.9 0 0 0.1"/>
        <body name="c" pos="0 0 -1">
          <joint name="jc" type="slide" axis="1 0 0" pos="0 0 0.1"/>
          <geom type="capsule" density="500" fromto="0 0 0 0.5 0 0" size="0.04"/>
        </body>
      </body>
    </body>
  </worldbody>
  <keyframe>
    <key qpos="0.3 -0.2 0.1" qvel="1 0 0.5"/>
  </keyframe>
</mujoco>
