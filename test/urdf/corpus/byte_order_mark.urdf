<?xml version="1.0" encoding="utf-8"?>
<!-- Saved by an editor that starts the file with a UTF-8 byte order mark. -->
<robot name="byte_order_mark">
  <link name="base_link"/>
  <link name="link_a"/>
  <link name="link_b"/>
  <joint name="joint_a" type="revolute">
    <parent link="base_link"/>
    <child link="link_a"/>
    <origin xyz="0 0 0.3" rpy="0 0 0.5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="10" velocity="1"/>
  </joint>
  <joint name="joint_b" type="prismatic">
    <parent link="link_a"/>
    <child link="link_b"/>
    <origin xyz="0.2 0 0" rpy="0 -0.4 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-0.1" upper="0.3" effort="10" velocity="0.2"/>
  </joint>
</robot>
