<!-- Default classes: the same model as defaults_flat.xml, which writes every
     value out (tests/mjcf.cmake, mjcf.defaults: their conversions must be the
     same file). The top-level class (main), a nested class inheriting from
     its parent (box -> heavy), childclass on a body, class on an element
     overriding it, an element's own orientation replacing the class's. -->
<mujoco model="defaults">
  <compiler angle="radian"/>
  <default>
    <joint axis="0 1 0" damping="0.1"/>
    <geom type="capsule" size="0.05" density="500"/>
    <site size="0.01"/>
    <default class="box">
      <geom type="box" size="0.1 0.2 0.3" euler="0 0.3 0"/>
      <default class="heavy">
        <geom density="2000"/>
      </default>
    </default>
    <default class="slider">
      <joint type="slide" axis="1 0 0" pos="0 0 0.1"/>
    </default>
  </default>
  <worldbody>
    <body name="a">
      <joint name="ja"/>
      <geom fromto="0 0 0 0 0 -1"/>
      <body name="b" pos="0 0 -1" childclass="box">
        <joint name="jb"/>
        <geom/>
        <geom class="heavy" pos="0 0 -0.5" quat="0.9 0 0 0.1"/>
        <body name="c" pos="0 0 -1">
          <joint name="jc" class="slider"/>
          <geom class="main" fromto="0 0 0 0.5 0 0" size="0.04"/>
        </body>
      </body>
    </body>
  </worldbody>
  <keyframe>
    <key qpos="0.3 -0.2 0.1" qvel="1 0 0.5"/>
  </keyframe>
</mujoco>
