<?xml version="1.0"?>
<!-- A planar joint: joint states cannot drive it (robot_state_publisher
     publishes it fixed at its origin). -->
<robot name="planar_joint">
  <link name="floor"/>
  <link name="puck"/>
  <link name="arm"/>
  <joint name="floor_to_puck" type="planar">
    <parent link="floor"/>
    <child link="puck"/>
    <origin xyz="0 0 0.02"/>
    <axis xyz="0 0 1"/>
    <limit effort="10" velocity="1"/>
  </joint>
  <joint name="arm_joint" type="revolute">
    <parent link="puck"/>
    <child link="arm"/>
    <origin xyz="0 0 0.05"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
