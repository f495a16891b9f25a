<?xml version="1.0"?>
<!-- A mobile base on a floating joint from the world: joint states cannot
     drive it (robot_state_publisher publishes nothing for it). -->
<robot name="floating_joint">
  <link name="world"/>
  <link name="base_link"/>
  <link name="mast"/>
  <joint name="world_to_base" type="floating">
    <parent link="world"/>
    <child link="base_link"/>
    <origin xyz="0 0 0.1"/>
  </joint>
  <joint name="mast_joint" type="prismatic">
    <parent link="base_link"/>
    <child link="mast"/>
    <origin xyz="0 0 0.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.5" effort="100" velocity="0.1"/>
  </joint>
</robot>
