<?xml version="1.0"?>
<!-- Test arm built from boxes; inertias are those of the boxes. -->
<robot name="planar2">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="50" velocity="3"/>
  </joint>
  <link name="link1">
    <visual><origin xyz="0.15 0 0"/><geometry><box size="0.3 0.04 0.04"/></geometry><material name="m_link1"><color rgba="0.2 0.5 0.8 1"/></material></visual>
    <inertial><origin xyz="0.15 0 0"/><mass value="1.0"/><inertia ixx="0.000266667" ixy="0" ixz="0" iyy="0.00763333" iyz="0" izz="0.00763333"/></inertial>
  </link>
  <joint name="j2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="50" velocity="3"/>
  </joint>
  <link name="link2">
    <visual><origin xyz="0.125 0 0"/><geometry><box size="0.25 0.03 0.03"/></geometry><material name="m_link2"><color rgba="0.2 0.5 0.8 1"/></material></visual>
    <inertial><origin xyz="0.125 0 0"/><mass value="0.5"/><inertia ixx="7.5e-05" ixy="0" ixz="0" iyy="0.00264167" iyz="0" izz="0.00264167"/></inertial>
  </link>
  <joint name="tip_joint" type="fixed"><parent link="link2"/><child link="tip"/><origin xyz="0.25 0 0"/></joint>
  <link name="tip"/>
</robot>
