<?xml version="1.0" encoding="utf-8"?>
<!-- =================================================================================== -->
<!-- |    Written out by xacro from scara.urdf.xacro: change that file, not this one     | -->
<!-- |    (a test file shaped like xacro's output: header, namespace, number format)   | -->
<!-- =================================================================================== -->
<robot name="scara" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <material name="grey">
    <color rgba="0.5 0.5 0.5 1.0"/>
  </material>
  <material name="orange">
    <color rgba="1.0 0.4235294117647059 0.0392156862745098 1.0"/>
  </material>
  <!-- base -->
  <link name="base_link">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.1"/>
      <mass value="4.0"/>
      <inertia ixx="0.0213333" ixy="0.0" ixz="0.0" iyy="0.0213333" iyz="0.0" izz="0.02"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0.1"/>
      <geometry>
        <cylinder length="0.2" radius="0.1"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0.1"/>
      <geometry>
        <cylinder length="0.2" radius="0.1"/>
      </geometry>
    </collision>
  </link>
  <link name="arm_1">
    <inertial>
      <origin rpy="0 0 0" xyz="0.125 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.00520833" iyz="0" izz="0.00520833"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="0.125 0 0"/>
      <geometry>
        <box size="0.05 0.05 0.25"/>
      </geometry>
      <material name="orange"/>
    </visual>
  </link>
  <link name="arm_2">
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="0.1 0 0"/>
      <geometry>
        <box size="0.04 0.04 0.2"/>
      </geometry>
      <material name="orange"/>
    </visual>
  </link>
  <link name="quill"/>
  <link name="tool0"/>
  <joint name="joint_1" type="revolute">
    <origin rpy="0 0 0" xyz="0 0 0.225"/>
    <parent link="base_link"/>
    <child link="arm_1"/>
    <axis xyz="0 0 1"/>
    <limit effort="30.0" lower="-2.6179938779914944" upper="2.6179938779914944" velocity="3.141592653589793"/>
    <dynamics damping="0.1" friction="0.0"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <origin rpy="0 0 0" xyz="0.25 0 0.03"/>
    <parent link="arm_1"/>
    <child link="arm_2"/>
    <axis xyz="0 0 1"/>
    <limit effort="20.0" lower="-2.443460952792061" upper="2.443460952792061" velocity="3.141592653589793"/>
  </joint>
  <joint name="joint_3" type="prismatic">
    <origin rpy="3.141592653589793 -0.0 0" xyz="0.2 0 0"/>
    <parent link="arm_2"/>
    <child link="quill"/>
    <axis xyz="0 0 1"/>
    <limit effort="100.0" lower="0.0" upper="0.15" velocity="0.5"/>
    <safety_controller k_position="100" k_velocity="2" soft_lower_limit="0.005" soft_upper_limit="0.145"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <origin rpy="0 0 0" xyz="0 0 0.1"/>
    <parent link="quill"/>
    <child link="tool0"/>
    <axis xyz="0 0 1"/>
    <limit effort="5.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="6.283185307179586"/>
    <calibration rising="0.0"/>
  </joint>
  <gazebo reference="arm_1">
    <material>Gazebo/Orange</material>
  </gazebo>
  <transmission name="joint_1_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint_1">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="joint_1_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
</robot>
