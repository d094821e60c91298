<robot name="f">
<link name="base"><inertial><mass value="2"/><inertia ixx="1" iyy="1" izz="1"/></inertial><visual/></link>
<link name="arm"><inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="0.01" iyy="0.1" izz="0.1"/></inertial></link>
<joint name="j" type="prismatic"><parent link="base"/><child link="arm"/><axis xyz="1 0 0"/></joint>
<link name="p"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1"/></inertial></link>
<joint name="q" type="planar"><parent link="arm"/><child link="p"/><axis xyz="0 0 1"/></joint>
</robot>
