<?xml version="1.0"?>
<!-- Comments and processing instructions before the root element, and
     inside it, as tools and editors leave them. -->
<?xml-stylesheet type="text/xsl" href="robot.xsl"?>
<!-- ====================================================== -->
<?generator name="hand" version="1"?>
<robot name="prolog">
  <!-- the links -->
  <link name="base_link"><!-- no geometry --></link>
  <link name="wheel_left"/>
  <link name="wheel_right"/>
  <?note the joints follow?>
  <joint name="wheel_left_joint" type="continuous">
    <!-- a wheel -->
    <parent link="base_link"/>
    <child link="wheel_left"/>
    <origin xyz="0 0.2 0.05" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="wheel_right_joint" type="continuous">
    <parent link="base_link"/>
    <?where the wheel sits?>
    <child link="wheel_right"/>
    <origin xyz="0 -0.2 0.05" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 -1"/>
  </joint>
</robot>
