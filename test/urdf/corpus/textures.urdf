<?xml version="1.0"?>
<!-- Materials with textures: with a file name, with a colour too, and a
     texture element without a file name (urdfdom takes it; urdf_parser_py
     does not), as in the iCub description. -->
<robot name="textures">
  <material name="checker">
    <texture filename="package://textures_example/materials/checker.png"/>
  </material>
  <material name="skin">
    <color rgba="0.9 0.8 0.7 1"/>
    <texture/>
  </material>
  <link name="torso">
    <visual>
      <geometry><box size="0.2 0.3 0.4"/></geometry>
      <material name="checker"/>
    </visual>
  </link>
  <link name="neck">
    <visual>
      <geometry><cylinder radius="0.03" length="0.1"/></geometry>
      <material name="skin"/>
    </visual>
  </link>
  <link name="head">
    <visual>
      <geometry><sphere radius="0.1"/></geometry>
      <material name="face">
        <color rgba="0.9 0.8 0.7 1"/>
        <texture filename="package://textures_example/materials/face.png"/>
      </material>
    </visual>
  </link>
  <joint name="neck_pitch" type="revolute">
    <parent link="torso"/>
    <child link="neck"/>
    <origin xyz="0 0 0.25"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5" upper="0.5" effort="5" velocity="1"/>
  </joint>
  <joint name="neck_yaw" type="revolute">
    <parent link="neck"/>
    <child link="head"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="5" velocity="1"/>
  </joint>
</robot>
