<?xml version="1.0"?>
<!-- <gazebo> blocks at the robot level, with references, plugins and
     elements urdfdom does not know. -->
<robot name="gazebo_elements">
  <link name="base_footprint"/>
  <link name="base_link"/>
  <link name="caster"/>
  <link name="lidar"/>
  <joint name="footprint_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="base_link"/>
    <origin xyz="0 0 0.1"/>
  </joint>
  <joint name="caster_joint" type="continuous">
    <parent link="base_link"/>
    <child link="caster"/>
    <origin xyz="-0.2 0 -0.05"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="lidar_joint" type="revolute">
    <parent link="base_link"/>
    <child link="lidar"/>
    <origin xyz="0.1 0 0.2" rpy="0 0 0.2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="0.5" effort="1" velocity="1"/>
  </joint>
  <gazebo>
    <plugin name="diff_drive" filename="libgazebo_ros_diff_drive.so">
      <leftJoint>wheel_left_joint</leftJoint>
      <wheelSeparation>0.4</wheelSeparation>
    </plugin>
  </gazebo>
  <gazebo reference="caster">
    <mu1>0.01</mu1>
    <mu2>0.01</mu2>
    <material>Gazebo/Black</material>
  </gazebo>
  <gazebo reference="lidar">
    <sensor type="ray" name="scanner">
      <update_rate>10</update_rate>
      <ray><scan><horizontal><samples>360</samples></horizontal></scan></ray>
    </sensor>
  </gazebo>
</robot>
