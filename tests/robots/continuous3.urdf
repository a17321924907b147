<?xml version="1.0"?>
<!-- Test arm built from boxes; inertias are those of the boxes. -->
<robot name="continuous3">
  <link name="base"/>
  <joint name="yaw" type="continuous">
    <parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
  </joint>
  <link name="link1">
    <visual><origin xyz="0 0 0.1"/><geometry><box size="0.06 0.06 0.2"/></geometry><material name="m_link1"><color rgba="0.2 0.5 0.8 1"/></material></visual>
    <inertial><origin xyz="0 0 0.1"/><mass value="1.5"/><inertia ixx="0.00545" ixy="0" ixz="0" iyy="0.00545" iyz="0" izz="0.0009"/></inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="50" velocity="3"/>
  </joint>
  <link name="link2">
    <visual><origin xyz="0.15 0 0"/><geometry><box size="0.3 0.05 0.05"/></geometry><material name="m_link2"><color rgba="0.2 0.5 0.8 1"/></material></visual>
    <inertial><origin xyz="0.15 0 0"/><mass value="1.0"/><inertia ixx="0.000416667" ixy="0" ixz="0" iyy="0.00770833" iyz="0" izz="0.00770833"/></inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="3"/>
  </joint>
  <link name="link3">
    <visual><origin xyz="0.125 0 0"/><geometry><box size="0.25 0.04 0.04"/></geometry><material name="m_link3"><color rgba="0.2 0.5 0.8 1"/></material></visual>
    <inertial><origin xyz="0.125 0 0"/><mass value="0.6"/><inertia ixx="0.00016" ixy="0" ixz="0" iyy="0.003205" iyz="0" izz="0.003205"/></inertial>
  </link>
  <joint name="tip_joint" type="fixed"><parent link="link3"/><child link="tip"/><origin xyz="0.25 0 0"/></joint>
  <link name="tip"/>
</robot>
