<?xml version="1.0"?>
<!-- Mesh files that are not on this machine: kinematics need none of them
     (dq-fk check warns; with require-meshes it refuses). -->
<robot name="missing_meshes">
  <link name="base_link">
    <visual><geometry><mesh filename="package://no_such_description/meshes/base.dae"/></geometry></visual>
    <collision><geometry><mesh filename="package://no_such_description/meshes/base.stl"/></geometry></collision>
  </link>
  <link name="link_1">
    <visual><geometry><mesh filename="package://no_such_description/meshes/link_1.dae" scale="0.001 0.001 0.001"/></geometry></visual>
    <collision><geometry><mesh filename="package://no_such_description/meshes/link_1.stl"/></geometry></collision>
  </link>
  <link name="link_2">
    <visual><geometry><mesh filename="file:///nonexistent/folder/link_2.dae"/></geometry></visual>
  </link>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0 0 0.4" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/>
  </joint>
</robot>
