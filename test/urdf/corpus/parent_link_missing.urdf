<?xml version="1.0"?>
<!-- A joint naming a parent link the file does not hold: urdfdom refuses it. -->
<robot name="parent_link_missing">
  <link name="base_link"/>
  <link name="link_1"/>
  <joint name="joint_1" type="continuous">
    <parent link="base"/>
    <child link="link_1"/>
  </joint>
</robot>
