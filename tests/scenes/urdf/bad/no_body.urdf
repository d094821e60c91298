<robot name="r">
  <link name="world"/>
  <link name="a"/>
  <joint name="j" type="fixed"><parent link="world"/><child link="a"/></joint>
</robot>
