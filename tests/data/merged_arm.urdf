<?xml version="1.0"?>
<!-- A three-joint arm whose moving links each have URDF links merged into them by fixed joints,
     with collision primitives of their own (and one, the flange, with none): allowed contacts
     in part (tests/data/README.md). -->
<robot name="merged_arm">
  <link name="base"><collision><geometry><box size="0.3 0.3 0.1"/></geometry></collision></link>
  <link name="l1">
    <inertial><mass value="2"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.05" length="0.4"/></geometry></collision>
  </link>
  <link name="l1_cover"><collision><geometry><sphere radius="0.07"/></geometry></collision></link>
  <link name="l2">
    <inertial><mass value="1.5"/><inertia ixx="0.05" iyy="0.05" izz="0.05" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.2 0 0"/><geometry><box size="0.4 0.06 0.06"/></geometry></collision>
  </link>
  <link name="l2_motor"><collision><geometry><cylinder radius="0.04" length="0.1"/></geometry></collision></link>
  <link name="l3">
    <inertial><mass value="1"/><inertia ixx="0.02" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.15 0 0" rpy="0 1.5707963 0"/><geometry><cylinder radius="0.03" length="0.3"/></geometry></collision>
  </link>
  <link name="flange"/>
  <link name="hand"><collision><geometry><box size="0.05 0.12 0.04"/></geometry></collision></link>
  <link name="finger_left"><collision><origin xyz="0.04 0.04 0"/><geometry><box size="0.04 0.015 0.02"/></geometry></collision></link>
  <link name="finger_right"><collision><origin xyz="0.04 -0.04 0"/><geometry><box size="0.04 0.015 0.02"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="1"/></joint>
  <joint name="cover" type="fixed"><parent link="l1"/><child link="l1_cover"/><origin xyz="0 0 0.4"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.4"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="1"/></joint>
  <joint name="motor" type="fixed"><parent link="l2"/><child link="l2_motor"/><origin xyz="0.4 0 0" rpy="1.5707963 0 0"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0.4 0 0"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" velocity="1"/></joint>
  <joint name="to_flange" type="fixed"><parent link="l3"/><child link="flange"/><origin xyz="0.3 0 0"/></joint>
  <joint name="to_hand" type="fixed"><parent link="flange"/><child link="hand"/><origin xyz="0.025 0 0"/></joint>
  <joint name="left" type="fixed"><parent link="hand"/><child link="finger_left"/></joint>
  <joint name="right" type="fixed"><parent link="hand"/><child link="finger_right"/></joint>
</robot>
