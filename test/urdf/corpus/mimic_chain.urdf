<?xml version="1.0"?>
<!-- A gripper whose fingers follow one joint through a chain of mimic
     joints, with multipliers and offsets, on prismatic and revolute joints. -->
<robot name="mimic_chain">
  <link name="palm"/>
  <link name="driver"/>
  <link name="finger_a"/>
  <link name="finger_b"/>
  <link name="knuckle"/>
  <link name="knuckle_b"/>
  <joint name="driver_joint" type="prismatic">
    <parent link="palm"/>
    <child link="driver"/>
    <origin xyz="0 0 0.05"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.1"/>
  </joint>
  <joint name="finger_a_joint" type="prismatic">
    <parent link="palm"/>
    <child link="finger_a"/>
    <origin xyz="0 0.02 0.1"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.04" upper="0" effort="20" velocity="0.1"/>
    <mimic joint="driver_joint" multiplier="-1"/>
  </joint>
  <joint name="finger_b_joint" type="prismatic">
    <parent link="palm"/>
    <child link="finger_b"/>
    <origin xyz="0 -0.02 0.1"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.04" upper="0.04" effort="20" velocity="0.1"/>
    <mimic joint="finger_a_joint" multiplier="-0.5" offset="0.002"/>
  </joint>
  <joint name="knuckle_joint" type="revolute">
    <parent link="palm"/>
    <child link="knuckle"/>
    <origin xyz="0.03 0 0.08" rpy="0 0 0.3"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="5" velocity="1"/>
    <mimic joint="driver_joint" multiplier="20" offset="-0.1"/>
  </joint>
  <joint name="knuckle_z_joint" type="revolute">
    <parent link="knuckle"/>
    <child link="knuckle_b"/>
    <origin xyz="0 0 0.04"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="5" velocity="1"/>
    <mimic joint="knuckle_joint" multiplier="1.2"/>
  </joint>
</robot>
