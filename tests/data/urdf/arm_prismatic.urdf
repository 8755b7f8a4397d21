<?xml version="1.0"?>
<!-- mdyn test gantry (5 moving joints): prismatic joints along coordinate and
     general axes, a revolute and a continuous joint, rotated inertial
     origins. Made-up, physically valid numbers. -->
<robot name="arm_prismatic">
  <link name="frame"/>
  <joint name="x_slide" type="prismatic">
    <parent link="frame"/>
    <child link="carriage"/>
    <origin xyz="0.1 0 0.8" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="300" velocity="1.0"/>
    <dynamics damping="5.0" friction="2.0"/>
  </joint>
  <link name="carriage">
    <inertial>
      <origin xyz="0 0.02 0.01" rpy="0 0 0.4"/>
      <mass value="6.0"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.07"/>
    </inertial>
  </link>
  <joint name="z_slide" type="prismatic">
    <parent link="carriage"/>
    <child link="ram"/>
    <origin xyz="0 0.1 0" rpy="3.141592653589793 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.4" effort="400" velocity="0.8"/>
  </joint>
  <link name="ram">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0.1 0.2 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.04" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.004"/>
    </inertial>
  </link>
  <joint name="wrist" type="revolute">
    <parent link="ram"/>
    <child link="wrist_link"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="30" velocity="3"/>
  </joint>
  <link name="wrist_link">
    <inertial>
      <origin xyz="0.05 0 0.02" rpy="0 0.4 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.0025"/>
    </inertial>
  </link>
  <joint name="tele" type="prismatic">
    <parent link="wrist_link"/>
    <child link="tele_link"/>
    <origin xyz="0.1 0 0" rpy="0 0.3 0"/>
    <axis xyz="0.48 0.6 0.64"/>
    <limit lower="-0.1" upper="0.15" effort="50" velocity="0.3"/>
  </joint>
  <link name="tele_link">
    <inertial>
      <origin xyz="0.03 0.01 0" rpy="0.5 0 0.5"/>
      <mass value="0.7"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0006" iyz="0" izz="0.0007"/>
    </inertial>
  </link>
  <joint name="spin" type="continuous">
    <parent link="tele_link"/>
    <child link="spindle"/>
    <origin xyz="0.08 0 0" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="spindle">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
</robot>
