<robot name="r">
  <link name="world"/>
  <link name="a">
    <inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1"/></inertial>
</robot>
