<robot name="t">
<link name="base"><inertial><mass value="1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial><collision><geometry><box size="0.2 0.15 0.04"/></geometry></collision></link>
<joint name="j0_0" type="revolute"><parent link="base"/><child link="l0_0"/><origin xyz="0.1 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="1.5" velocity="6"/></joint>
<link name="l0_0"><inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
<joint name="j0_1" type="revolute"><parent link="l0_0"/><child link="l0_1"/><origin xyz="0.05 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1.5" velocity="6"/></joint>
<link name="l0_1"><inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
<joint name="j0_2" type="revolute"><parent link="l0_1"/><child link="l0_2"/><origin xyz="0.05 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1.5" velocity="6"/></joint>
<link name="l0_2"><inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial><collision><origin xyz="0.08 0 0"/><geometry><sphere radius="0.01"/></geometry></collision></link>
<joint name="j1_0" type="revolute"><parent link="base"/><child link="l1_0"/><origin xyz="0.05 0.0866025 0" rpy="0 0 1.0472"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="1.5" velocity="6"/></joint>
<link name="l1_0"><inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
<joint name="j1_1" type="revolute"><parent link="l1_0"/><child link="l1_1"/><origin xyz="0.05 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1.5" velocity="6"/></joint>
<link name="l1_1"><inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
<joint name="j1_2" type="revolute"><parent link="l1_1"/><child link="l1_2"/><origin xyz="0.05 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1.5" velocity="6"/></joint>
<link name="l1_2"><inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial><collision><origin xyz="0.08 0 0"/><geometry><sphere radius="0.01"/></geometry></collision></link>
<joint name="j2_0" type="revolute"><parent link="base"/><child link="l2_0"/><origin xyz="-0.05 0.0866025 0" rpy="0 0 2.0944"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="1.5" velocity="6"/></joint>
<link name="l2_0"><inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
<joint name="j2_1" type="revolute"><parent link="l2_0"/><child link="l2_1"/><origin xyz="0.05 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1.5" velocity="6"/></joint>
<link name="l2_1"><inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
<joint name="j2_2" type="revolute"><parent link="l2_1"/><child link="l2_2"/><origin xyz="0.05 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1.5" velocity="6"/></joint>
<link name="l2_2"><inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial><collision><origin xyz="0.08 0 0"/><geometry><sphere radius="0.01"/></geometry></collision></link>
<joint name="j3_0" type="revolute"><parent link="base"/><child link="l3_0"/><origin xyz="-0.1 1.22465e-17 0" rpy="0 0 3.14159"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="1.5" velocity="6"/></joint>
<link name="l3_0"><inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
<joint name="j3_1" type="revolute"><parent link="l3_0"/><child link="l3_1"/><origin xyz="0.05 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1.5" velocity="6"/></joint>
<link name="l3_1"><inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
<joint name="j3_2" type="revolute"><parent link="l3_1"/><child link="l3_2"/><origin xyz="0.05 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1.5" velocity="6"/></joint>
<link name="l3_2"><inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial><collision><origin xyz="0.08 0 0"/><geometry><sphere radius="0.01"/></geometry></collision></link>
<joint name="j4_0" type="revolute"><parent link="base"/><child link="l4_0"/><origin xyz="-0.05 -0.0866025 0" rpy="0 0 4.18879"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="1.5" velocity="6"/></joint>
<link name="l4_0"><inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
<joint name="j4_1" type="revolute"><parent link="l4_0"/><child link="l4_1"/><origin xyz="0.05 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1.5" velocity="6"/></joint>
<link name="l4_1"><inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
<joint name="j4_2" type="revolute"><parent link="l4_1"/><child link="l4_2"/><origin xyz="0.05 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1.5" velocity="6"/></joint>
<link name="l4_2"><inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial><collision><origin xyz="0.08 0 0"/><geometry><sphere radius="0.01"/></geometry></collision></link>
<joint name="j5_0" type="revolute"><parent link="base"/><child link="l5_0"/><origin xyz="0.05 -0.0866025 0" rpy="0 0 5.23599"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="1.5" velocity="6"/></joint>
<link name="l5_0"><inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
<joint name="j5_1" type="revolute"><parent link="l5_0"/><child link="l5_1"/><origin xyz="0.05 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1.5" velocity="6"/></joint>
<link name="l5_1"><inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
<joint name="j5_2" type="revolute"><parent link="l5_1"/><child link="l5_2"/><origin xyz="0.05 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1.5" velocity="6"/></joint>
<link name="l5_2"><inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial><collision><origin xyz="0.08 0 0"/><geometry><sphere radius="0.01"/></geometry></collision></link>
</robot>
