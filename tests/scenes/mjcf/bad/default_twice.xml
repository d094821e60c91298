<mujoco>
  <default>
    <default class="arm"><joint axis="0 1 0"/></default>
    <default class="leg">
      <default class="arm"><joint axis="1 0 0"/></default>
    </default>
  </default>
  <worldbody>
    <body name="a"><joint/><inertial mass="1" diaginertia="1 1 1"/></body>
  </worldbody>
</mujoco>
