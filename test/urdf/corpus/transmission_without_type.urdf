<?xml version="1.0"?>
<!-- Transmissions without a type, in both styles: urdfdom does not read
     transmissions; urdf_parser_py refuses these. -->
<robot name="transmission_without_type">
  <link name="chassis"/>
  <link name="wheel"/>
  <link name="steer"/>
  <joint name="steer_joint" type="revolute">
    <parent link="chassis"/>
    <child link="steer"/>
    <origin xyz="0.3 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.6" upper="0.6" effort="10" velocity="1"/>
  </joint>
  <joint name="wheel_joint" type="continuous">
    <parent link="steer"/>
    <child link="wheel"/>
    <origin xyz="0 0 -0.1" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <transmission name="steer_transmission">
    <joint name="steer_joint"/>
    <actuator name="steer_motor"/>
    <mechanicalReduction>20</mechanicalReduction>
  </transmission>
  <transmission name="wheel_transmission">
    <joint name="wheel_joint">
      <hardwareInterface>hardware_interface/VelocityJointInterface</hardwareInterface>
    </joint>
    <actuator name="wheel_motor"/>
  </transmission>
</robot>
