<?xml version="1.0"?>
<!-- A mimic chain whose follower's name sorts before the joint it follows:
     robot_state_publisher 1.15 sets mimic joints in name order, one pass,
     so it never sets a_follower_joint; the chain itself is well-defined. -->
<robot name="mimic_chain_reverse_order">
  <link name="base"/>
  <link name="lead"/>
  <link name="middle"/>
  <link name="last"/>
  <joint name="lead_joint" type="revolute">
    <parent link="base"/>
    <child link="lead"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="5" velocity="1"/>
  </joint>
  <joint name="z_follower_joint" type="revolute">
    <parent link="lead"/>
    <child link="middle"/>
    <origin xyz="0.2 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="5" velocity="1"/>
    <mimic joint="lead_joint" multiplier="-1" offset="0.25"/>
  </joint>
  <joint name="a_follower_joint" type="revolute">
    <parent link="middle"/>
    <child link="last"/>
    <origin xyz="0.2 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="5" velocity="1"/>
    <mimic joint="z_follower_joint" multiplier="2"/>
  </joint>
</robot>
