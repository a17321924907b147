<?xml version="1.0"?>
<!-- Test arm built from boxes; inertias are those of the boxes. -->
<robot name="branched">
  <link name="torso"/>
  <joint name="l1" type="revolute">
    <parent link="torso"/><child link="l_link1"/>
    <origin xyz="0 0.2 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="50" velocity="3"/>
  </joint>
  <link name="l_link1">
    <visual><origin xyz="0.15 0 0"/><geometry><box size="0.3 0.04 0.04"/></geometry><material name="m_l_link1"><color rgba="0.2 0.5 0.8 1"/></material></visual>
    <inertial><origin xyz="0.15 0 0"/><mass value="1.0"/><inertia ixx="0.000266667" ixy="0" ixz="0" iyy="0.00763333" iyz="0" izz="0.00763333"/></inertial>
  </link>
  <joint name="l2" type="revolute">
    <parent link="l_link1"/><child link="l_link2"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="50" velocity="3"/>
  </joint>
  <link name="l_link2">
    <visual><origin xyz="0.125 0 0"/><geometry><box size="0.25 0.03 0.03"/></geometry><material name="m_l_link2"><color rgba="0.2 0.5 0.8 1"/></material></visual>
    <inertial><origin xyz="0.125 0 0"/><mass value="0.5"/><inertia ixx="7.5e-05" ixy="0" ixz="0" iyy="0.00264167" iyz="0" izz="0.00264167"/></inertial>
  </link>
  <joint name="l_tip_joint" type="fixed"><parent link="l_link2"/><child link="left_tip"/><origin xyz="0.25 0 0"/></joint>
  <link name="left_tip"/>
  <joint name="r1" type="revolute">
    <parent link="torso"/><child link="r_link1"/>
    <origin xyz="0 -0.2 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="50" velocity="3"/>
  </joint>
  <link name="r_link1">
    <visual><origin xyz="0 0 0.1"/><geometry><box size="0.06 0.06 0.2"/></geometry><material name="m_r_link1"><color rgba="0.2 0.5 0.8 1"/></material></visual>
    <inertial><origin xyz="0 0 0.1"/><mass value="1.5"/><inertia ixx="0.00545" ixy="0" ixz="0" iyy="0.00545" iyz="0" izz="0.0009"/></inertial>
  </link>
  <joint name="r2" type="revolute">
    <parent link="r_link1"/><child link="r_link2"/>
    <origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="50" velocity="3"/>
  </joint>
  <link name="r_link2">
    <visual><origin xyz="0.15 0 0"/><geometry><box size="0.3 0.05 0.05"/></geometry><material name="m_r_link2"><color rgba="0.2 0.5 0.8 1"/></material></visual>
    <inertial><origin xyz="0.15 0 0"/><mass value="1.0"/><inertia ixx="0.000416667" ixy="0" ixz="0" iyy="0.00770833" iyz="0" izz="0.00770833"/></inertial>
  </link>
  <joint name="r3" type="revolute">
    <parent link="r_link2"/><child link="r_link3"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="3"/>
  </joint>
  <link name="r_link3">
    <visual><origin xyz="0.125 0 0"/><geometry><box size="0.25 0.04 0.04"/></geometry><material name="m_r_link3"><color rgba="0.2 0.5 0.8 1"/></material></visual>
    <inertial><origin xyz="0.125 0 0"/><mass value="0.6"/><inertia ixx="0.00016" ixy="0" ixz="0" iyy="0.003205" iyz="0" izz="0.003205"/></inertial>
  </link>
  <joint name="r_tip_joint" type="fixed"><parent link="r_link3"/><child link="right_tip"/><origin xyz="0.25 0 0"/></joint>
  <link name="right_tip"/>
</robot>
