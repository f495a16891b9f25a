<?xml version='1.0' encoding='ascii'?>
<!-- An ascii declaration, in single quotes: a pan-tilt head. -->
<robot name="declared_ascii">
  <link name="mount"/>
  <link name="pan_link"/>
  <link name="tilt_link"/>
  <link name="camera_optical"/>
  <joint name="pan" type="continuous">
    <parent link="mount"/>
    <child link="pan_link"/>
    <origin xyz="0 0 0.05"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="tilt" type="revolute">
    <parent link="pan_link"/>
    <child link="tilt_link"/>
    <origin xyz="0.02 0 0.04" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.8" upper="1.2" effort="5" velocity="3"/>
  </joint>
  <joint name="optical" type="fixed">
    <parent link="tilt_link"/>
    <child link="camera_optical"/>
    <origin xyz="0.03 0 0" rpy="-1.5707963267948966 0 -1.5707963267948966"/>
  </joint>
</robot>
