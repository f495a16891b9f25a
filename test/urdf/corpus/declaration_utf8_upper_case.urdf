<?xml version="1.0" encoding="UTF-8"?>
<!-- The declaration spelled in capitals; a gantry of one slide and one
     turntable (a "Drehtisch", 360°). -->
<robot name="declared_UTF8">
  <link name="frame"/>
  <link name="carriage"/>
  <link name="turntable"/>
  <joint name="slide" type="prismatic">
    <parent link="frame"/>
    <child link="carriage"/>
    <origin xyz="0.1 0.2 1.0" rpy="0.1 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.2" effort="500" velocity="0.5"/>
  </joint>
  <joint name="turn" type="revolute">
    <parent link="carriage"/>
    <child link="turntable"/>
    <origin xyz="0 0 -0.2" rpy="3.141592653589793 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.57" upper="1.57" effort="20" velocity="1"/>
  </joint>
</robot>
