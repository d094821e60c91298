<robot name="r">
  <link name="world"/>
  <link name="a"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1"/></inertial></link>
  <joint name="j1" type="continuous"><parent link="world"/><child link="a"/></joint>
  <joint name="j2" type="continuous"><parent link="world"/><child link="a"/></joint>
</robot>
