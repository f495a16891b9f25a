<?xml version="1.0"?>
<!-- An origin xyz of two numbers: urdfdom refuses it. -->
<robot name="origin_with_two_numbers">
  <link name="base_link"/>
  <link name="link_1"/>
  <joint name="joint_1" type="fixed">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0.1 0.2" rpy="0 0 0"/>
  </joint>
</robot>
