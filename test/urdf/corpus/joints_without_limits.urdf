<?xml version="1.0"?>
<!-- Joints without limits: continuous joints without <limit>, a fixed
     joint, and a revolute joint whose <limit> gives only effort and velocity
     (lower and upper are then 0, as in urdfdom). -->
<robot name="joints_without_limits">
  <link name="hub"/>
  <link name="rotor"/>
  <link name="blade"/>
  <link name="tip"/>
  <link name="sensor"/>
  <joint name="rotor_joint" type="continuous">
    <parent link="hub"/>
    <child link="rotor"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="blade_joint" type="continuous">
    <parent link="rotor"/>
    <child link="blade"/>
    <origin xyz="0.3 0 0" rpy="0.2 0 0"/>
    <axis xyz="1 0 0"/>
  </joint>
  <joint name="tip_joint" type="revolute">
    <parent link="blade"/>
    <child link="tip"/>
    <origin xyz="0.5 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="1" velocity="1"/>
  </joint>
  <joint name="sensor_joint" type="fixed">
    <parent link="hub"/>
    <child link="sensor"/>
    <origin xyz="0 0.1 0" rpy="0 0 1"/>
  </joint>
</robot>
