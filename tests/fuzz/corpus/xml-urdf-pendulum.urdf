<robot name="p" xmlns:kanesim="k">
<link name="world"/>
<link name="a"><inertial><origin xyz="0 0 -0.5" rpy="0 0.3 0"/><mass value="1"/><inertia ixx="0.08" ixy="0" ixz="0" iyy="0.08" iyz="0" izz="0.001"/></inertial></link>
<link name="tool"/>
<link name="b"><inertial><origin xyz="0 0 -0.5"/><mass value="0.5"/><inertia ixx="0.04" iyy="0.04" izz="0.001"/></inertial></link>
<joint name="s" type="continuous"><parent link="world"/><child link="a"/><origin xyz="0 0 2"/><axis xyz="0 1 0"/></joint>
<joint name="m" type="fixed"><parent link="a"/><child link="tool"/><origin xyz="0 0 -1"/></joint>
<joint name="e" type="revolute"><parent link="tool"/><child link="b"/><axis xyz="0 1 1"/><limit lower="-1" upper="1"/></joint>
<kanesim:loop_joint name="c" type="distance" length="1.5"><parent link="world"/><child link="b"/><parent_origin xyz="1 0 1"/></kanesim:loop_joint>
<kanesim:initial joint="s" q0="0.5" u0="0.1"/>
<kanesim:gravity xyz="0 0 -9.81"/>
</robot>
