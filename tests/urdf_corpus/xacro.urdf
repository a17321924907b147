<?xml version="1.0"?>
<robot name="arm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:property name="len" value="0.3"/>
  <link name="base_link"/>
  <joint name="j" type="revolute">
    <parent link="base_link"/><child link="l1"/>
    <origin xyz="0 0 ${len}"/>
  </joint>
  <link name="l1"/>
</robot>
