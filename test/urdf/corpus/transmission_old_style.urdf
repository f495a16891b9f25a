<?xml version="1.0"?>
<!-- Transmissions in the old style (type as an attribute), as in the PR2
     description. -->
<robot name="transmission_old_style">
  <link name="torso"/>
  <link name="head_pan_link"/>
  <link name="head_tilt_link"/>
  <joint name="head_pan_joint" type="revolute">
    <parent link="torso"/>
    <child link="head_pan_link"/>
    <origin xyz="-0.01707 0 0.38145"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.857" upper="2.857" effort="6" velocity="6"/>
    <safety_controller k_position="100" k_velocity="1.5" soft_lower_limit="-2.7" soft_upper_limit="2.7"/>
  </joint>
  <joint name="head_tilt_joint" type="revolute">
    <parent link="head_pan_link"/>
    <child link="head_tilt_link"/>
    <origin xyz="0.068 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.37" upper="1.29" effort="100" velocity="5"/>
    <calibration falling="1.12"/>
  </joint>
  <transmission type="pr2_mechanism_model/SimpleTransmission" name="head_pan_trans">
    <actuator name="head_pan_motor"/>
    <joint name="head_pan_joint"/>
    <mechanicalReduction>6.0</mechanicalReduction>
  </transmission>
  <transmission type="pr2_mechanism_model/SimpleTransmission" name="head_tilt_trans">
    <actuator name="head_tilt_motor"/>
    <joint name="head_tilt_joint"/>
    <mechanicalReduction>6.0</mechanicalReduction>
  </transmission>
</robot>
