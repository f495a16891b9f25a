<?xml version="1.0"?>
<!-- Visual materials given by name only: defined at the top, defined after
     their first use, defined inline in another link, and not defined at
     all (RViz then draws the default colour). -->
<robot name="materials_by_name">
  <material name="blue">
    <color rgba="0 0 0.8 1"/>
  </material>
  <link name="base_link">
    <visual>
      <geometry><box size="0.3 0.3 0.1"/></geometry>
      <material name="blue"/>
    </visual>
  </link>
  <link name="column">
    <visual>
      <geometry><cylinder radius="0.05" length="0.5"/></geometry>
      <material name="white"/>
    </visual>
  </link>
  <link name="arm">
    <visual>
      <geometry><box size="0.4 0.05 0.05"/></geometry>
      <material name="red"><color rgba="0.8 0 0 1"/></material>
    </visual>
  </link>
  <link name="hand">
    <visual>
      <geometry><sphere radius="0.04"/></geometry>
      <material name="red"/>
    </visual>
    <visual>
      <geometry><sphere radius="0.02"/></geometry>
      <material name="chrome"/>
    </visual>
  </link>
  <material name="white">
    <color rgba="1 1 1 1"/>
  </material>
  <joint name="column_joint" type="prismatic">
    <parent link="base_link"/>
    <child link="column"/>
    <origin xyz="0 0 0.05"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.5" effort="100" velocity="0.1"/>
  </joint>
  <joint name="arm_joint" type="revolute">
    <parent link="column"/>
    <child link="arm"/>
    <origin xyz="0 0 0.5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/>
  </joint>
  <joint name="hand_joint" type="fixed">
    <parent link="arm"/>
    <child link="hand"/>
    <origin xyz="0.4 0 0"/>
  </joint>
</robot>
