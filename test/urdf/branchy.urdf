<?xml version="1.0"?>
<!-- A test robot with every joint type dq_fk supports: a branch at the torso,
     fixed joints with rotated origins, a prismatic lift along a skew axis,
     continuous and revolute joints about non-axis directions, and mimic
     joints (a gripper finger mimicking another, and a mimic of a mimic). -->
<robot name="branchy">
  <link name="world"/>
  <link name="base"/>
  <link name="lift"/>
  <link name="torso"/>
  <link name="left_upper"/>
  <link name="left_lower"/>
  <link name="left_tool"/>
  <link name="right_upper"/>
  <link name="finger_a"/>
  <link name="finger_b"/>
  <link name="finger_c"/>
  <link name="camera"/>
  <joint name="world_to_base" type="fixed">
    <parent link="world"/><child link="base"/>
    <origin xyz="0.5 -0.2 0.1" rpy="0.1 -0.2 0.3"/>
  </joint>
  <joint name="lift_joint" type="prismatic">
    <parent link="base"/><child link="lift"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="0.2 0.1 1"/>
    <limit lower="0" upper="0.8" effort="100" velocity="0.5"/>
  </joint>
  <joint name="torso_joint" type="continuous">
    <parent link="lift"/><child link="torso"/>
    <origin xyz="0.05 0 0.2" rpy="0 0.4 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="left_shoulder" type="revolute">
    <parent link="torso"/><child link="left_upper"/>
    <origin xyz="0 0.25 0.1" rpy="1.5707963267948966 0 0"/>
    <axis xyz="1 1 0"/>
    <limit lower="-2" upper="2" effort="50" velocity="1"/>
  </joint>
  <joint name="left_elbow" type="revolute">
    <parent link="left_upper"/><child link="left_lower"/>
    <origin xyz="0.3 0 0" rpy="0 0 -0.7"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.5" upper="0.5" effort="50" velocity="1"/>
  </joint>
  <joint name="left_tool_joint" type="fixed">
    <parent link="left_lower"/><child link="left_tool"/>
    <origin xyz="0.2 0.01 -0.02" rpy="3.141592653589793 0 1.5707963267948966"/>
  </joint>
  <joint name="right_shoulder" type="revolute">
    <parent link="torso"/><child link="right_upper"/>
    <origin xyz="0 -0.25 0.1" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-3" upper="3" effort="50" velocity="1"/>
  </joint>
  <joint name="finger_a_joint" type="prismatic">
    <parent link="right_upper"/><child link="finger_a"/>
    <origin xyz="0.3 0.02 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="10" velocity="0.1"/>
  </joint>
  <joint name="finger_b_joint" type="prismatic">
    <parent link="right_upper"/><child link="finger_b"/>
    <origin xyz="0.3 -0.02 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.04" upper="0" effort="10" velocity="0.1"/>
    <mimic joint="finger_a_joint" multiplier="-1" offset="0"/>
  </joint>
  <joint name="finger_c_joint" type="revolute">
    <parent link="right_upper"/><child link="finger_c"/>
    <origin xyz="0.32 0 0.01" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="0.1"/>
    <mimic joint="finger_b_joint" multiplier="5" offset="0.1"/>
  </joint>
  <joint name="camera_joint" type="fixed">
    <parent link="torso"/><child link="camera"/>
    <origin xyz="0.1 0 0.4" rpy="-1.5707963267948966 0 -1.5707963267948966"/>
  </joint>
</robot>
