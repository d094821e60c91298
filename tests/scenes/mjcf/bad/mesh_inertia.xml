<mujoco>
  <worldbody>
    <body name="a">
      <joint type="hinge"/>
      <geom type="mesh" mesh="m"/>
    </body>
  </worldbody>
</mujoco>
