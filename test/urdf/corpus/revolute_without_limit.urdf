<?xml version="1.0"?>
<!-- A revolute joint needs a <limit>: urdfdom refuses the robot without it. -->
<robot name="revolute_without_limit">
  <link name="base_link"/>
  <link name="link_1"/>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.2"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
