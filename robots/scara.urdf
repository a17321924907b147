<?xml version="1.0"?>
<!--
  3-DOF RRP SCARA used to reproduce the Legendre robust task-space controller.
  Two revolute joints about the vertical axis, one prismatic quill moving down.
  Every moving link is one primitive of uniform density; its <inertial> is the closed-form
  inertia of the very shape drawn in <visual> (tests/test_scara_urdf.py recomputes it):
    link1  aluminium box 0.40 x 0.08 x 0.05 m, 2700 kg/m^3 -> 4.320 kg
    link2  aluminium box 0.30 x 0.06 x 0.04 m, 2700 kg/m^3 -> 1.944 kg
    quill  steel cylinder r = 0.012 m, h = 0.35 m, 7850 kg/m^3 -> 1.24294 kg
  See robots/README.md for the full parameter table.
-->
<robot name="scara">
  <material name="column"><color rgba="0.35 0.35 0.40 1"/></material>
  <material name="arm"><color rgba="0.85 0.45 0.10 1"/></material>
  <material name="quill"><color rgba="0.75 0.75 0.78 1"/></material>

  <link name="base_link">
    <visual>
      <origin xyz="0 0 0.275" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.55"/></geometry>
      <material name="column"/>
    </visual>
    <inertial>
      <origin xyz="0 0 0.275" rpy="0 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="0.26808" ixy="0" ixz="0" iyy="0.26808" iyz="0" izz="0.032"/>
    </inertial>
  </link>

  <joint name="shoulder" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.6" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="150" velocity="3.0"/>
  </joint>

  <link name="link1">
    <visual>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <geometry><box size="0.40 0.08 0.05"/></geometry>
      <material name="arm"/>
    </visual>
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="4.32"/>
      <inertia ixx="0.003204" ixy="0" ixz="0" iyy="0.0585" iyz="0" izz="0.059904"/>
    </inertial>
  </link>

  <joint name="elbow" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.4 0 0.045" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" effort="100" velocity="3.0"/>
  </joint>

  <link name="link2">
    <visual>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <geometry><box size="0.30 0.06 0.04"/></geometry>
      <material name="arm"/>
    </visual>
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="1.944"/>
      <inertia ixx="0.0008424" ixy="0" ixz="0" iyy="0.0148392" iyz="0" izz="0.0151632"/>
    </inertial>
  </link>

  <!-- q = 0: quill centred on the arm; q > 0 lowers the quill (axis points down). -->
  <joint name="quill" type="prismatic">
    <parent link="link2"/>
    <child link="quill"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.0" upper="0.2" effort="400" velocity="0.5"/>
  </joint>

  <link name="quill">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.35"/></geometry>
      <material name="quill"/>
    </visual>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.2429397"/>
      <inertia ixx="0.0127330888" ixy="0" ixz="0" iyy="0.0127330888" iyz="0" izz="0.0000894917"/>
    </inertial>
  </link>

  <joint name="tool_joint" type="fixed">
    <parent link="quill"/>
    <child link="tool"/>
    <origin xyz="0 0 -0.175" rpy="0 0 0"/>
  </joint>

  <!-- Tip frame: bottom face of the quill, the controlled point X. -->
  <link name="tool"/>
</robot>
