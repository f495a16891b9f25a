<?xml version="1.0"?>
<!-- Visuals, collisions and inertials that urdfdom cannot read: it logs an
     error, leaves them out and takes the robot; so does dq_fk, with a
     warning for each. -->
<robot name="link_contents_urdfdom_skips">
  <link name="base_link">
    <visual>
      <geometry><box/></geometry>
    </visual>
    <collision>
      <geometry><capsule radius="0.1" length="0.3"/></geometry>
    </collision>
    <inertial>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial>
  </link>
  <link name="upper">
    <visual>
      <origin xyz="0 0"/>
      <geometry><mesh/></geometry>
    </visual>
    <inertial>
      <mass value="2"/>
    </inertial>
  </link>
  <link name="lower">
    <visual/>
  </link>
  <joint name="base_to_upper" type="revolute">
    <parent link="base_link"/>
    <child link="upper"/>
    <origin xyz="0 0 0.2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="upper_to_lower" type="revolute">
    <parent link="upper"/>
    <child link="lower"/>
    <origin xyz="0 0 0.3" rpy="0 0.5 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="0.5" effort="1" velocity="1"/>
  </joint>
</robot>
