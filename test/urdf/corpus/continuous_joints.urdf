<?xml version="1.0"?>
<!-- Continuous joints: without <axis> (x, urdfdom's default), with an axis
     of length 2 and a skew one (both normalised), with a <limit> whose
     lower and upper do not apply, with dynamics and a safety controller. -->
<robot name="continuous_joints">
  <link name="base"/>
  <link name="spinner_x"/>
  <link name="spinner_z"/>
  <link name="spinner_skew"/>
  <link name="spinner_limited"/>
  <joint name="default_axis" type="continuous">
    <parent link="base"/>
    <child link="spinner_x"/>
    <origin xyz="0.1 0 0"/>
  </joint>
  <joint name="long_axis" type="continuous">
    <parent link="spinner_x"/>
    <child link="spinner_z"/>
    <origin xyz="0 0.1 0" rpy="0.3 0.2 0.1"/>
    <axis xyz="0 0 2"/>
    <dynamics damping="0.7"/>
  </joint>
  <joint name="skew_axis" type="continuous">
    <parent link="spinner_z"/>
    <child link="spinner_skew"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="1 1 0"/>
    <dynamics friction="0.2"/>
  </joint>
  <joint name="limited_continuous" type="continuous">
    <parent link="spinner_skew"/>
    <child link="spinner_limited"/>
    <origin xyz="0.05 0.05 0.05"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.1" upper="0.1" effort="3" velocity="10"/>
    <safety_controller k_velocity="10"/>
  </joint>
</robot>
