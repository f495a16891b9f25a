<?xml version="1.0"?>
<!-- <dynamics> with neither damping nor friction: urdfdom refuses the joint. -->
<robot name="dynamics_without_values">
  <link name="base_link"/>
  <link name="link_1"/>
  <joint name="joint_1" type="continuous">
    <parent link="base_link"/>
    <child link="link_1"/>
    <axis xyz="0 0 1"/>
    <dynamics/>
  </joint>
</robot>
