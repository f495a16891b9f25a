<?xml version="1.0"?>
<!-- Two top-level materials of one name: urdfdom refuses the robot. -->
<robot name="material_defined_twice">
  <material name="steel"><color rgba="0.6 0.6 0.6 1"/></material>
  <material name="steel"><color rgba="0.7 0.7 0.7 1"/></material>
  <link name="base_link"/>
  <link name="link_1"/>
  <joint name="joint_1" type="fixed">
    <parent link="base_link"/>
    <child link="link_1"/>
  </joint>
</robot>
