<?xml version="1.0"?>
<!-- A <limit> needs effort and velocity: urdfdom refuses one without velocity. -->
<robot name="limit_without_velocity">
  <link name="base_link"/>
  <link name="link_1"/>
  <joint name="joint_1" type="prismatic">
    <parent link="base_link"/>
    <child link="link_1"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.2" effort="10"/>
  </joint>
</robot>
