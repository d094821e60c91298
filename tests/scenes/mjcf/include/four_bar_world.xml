<mujoco>
  <worldbody>
    <geom type="plane" size="5 5 0.1"/>
    <body name="crank">
      <joint name="pinA" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 0.5" mass="1" diaginertia="0.0834 0.0834 0.0001"/>
      <body name="coupler" pos="0 0 1">
        <joint name="pinB" axis="0 1 0"/>
        <inertial pos="1.5 0 2" quat="0.9486832980505138 0 0.31622776601683794 0" mass="2" diaginertia="4 4 0.01"/>
        <!-- relative to the main file's directory, as MuJoCo resolves it -->
        <include file="include/four_bar_rocker.xml"/>
      </body>
    </body>
  </worldbody>
  <!-- no such file beside the main file: relative to this file -->
  <include file="four_bar_equality.xml"/>
</mujoco>
