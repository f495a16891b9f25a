<?xml version="1.0"?>
<!-- A mimic joint whose target is not in the file (renamed when the
     gripper was): urdfdom takes it; dq_fk refuses it, naming both joints. -->
<robot name="mimic_missing_target">
  <link name="palm"/>
  <link name="left_finger"/>
  <link name="right_finger"/>
  <joint name="left_finger_joint" type="prismatic">
    <parent link="palm"/>
    <child link="left_finger"/>
    <origin xyz="0 0.01 0.1"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="10" velocity="0.1"/>
  </joint>
  <joint name="right_finger_joint" type="prismatic">
    <parent link="palm"/>
    <child link="right_finger"/>
    <origin xyz="0 -0.01 0.1"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="10" velocity="0.1"/>
    <mimic joint="gripper_finger_joint"/>
  </joint>
</robot>
