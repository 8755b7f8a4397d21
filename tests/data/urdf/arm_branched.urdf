<?xml version="1.0"?>
<!-- mdyn test robot (branched, 6 moving joints): a torso with two arms, tips
     left_hand and right_tool; the head joint leads to no tip and is locked
     at q = 0 (its mass is carried by the torso). Made-up, physically valid. -->
<robot name="arm_branched">
  <link name="base"/>
  <joint name="torso_yaw" type="revolute">
    <parent link="base"/>
    <child link="torso"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="200" velocity="1.5"/>
  </joint>
  <link name="torso">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0 0 0.2"/>
      <mass value="8.0"/>
      <inertia ixx="0.2" ixy="0" ixz="0" iyy="0.18" iyz="0" izz="0.08"/>
    </inertial>
  </link>
  <joint name="head_pan" type="revolute">
    <parent link="torso"/>
    <child link="head"/>
    <origin xyz="0 0 0.5" rpy="0 0 0.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="5" velocity="2"/>
  </joint>
  <link name="head">
    <inertial>
      <origin xyz="0.03 0 0.08" rpy="0.1 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.006" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.004"/>
    </inertial>
  </link>
  <joint name="l_shoulder" type="revolute">
    <parent link="torso"/>
    <child link="l_upper"/>
    <origin xyz="0 0.2 0.4" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="80" velocity="2"/>
  </joint>
  <link name="l_upper">
    <inertial>
      <origin xyz="0.12 0 0.01" rpy="0 0.3 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.012" iyz="0" izz="0.011"/>
    </inertial>
  </link>
  <joint name="l_elbow" type="revolute">
    <parent link="l_upper"/>
    <child link="l_fore"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-2.5" upper="0.2" effort="40" velocity="3"/>
  </joint>
  <link name="l_fore">
    <inertial>
      <origin xyz="0.1 0.005 0" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.0015" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.0055"/>
    </inertial>
  </link>
  <joint name="l_wrist_fixed" type="fixed">
    <parent link="l_fore"/>
    <child link="left_hand"/>
    <origin xyz="0.22 0 0" rpy="0 0 1.2"/>
  </joint>
  <link name="left_hand">
    <inertial>
      <origin xyz="0.03 0 0" rpy="0.2 0.1 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <joint name="r_shoulder" type="revolute">
    <parent link="torso"/>
    <child link="r_upper"/>
    <origin xyz="0 -0.2 0.4" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="80" velocity="2"/>
  </joint>
  <link name="r_upper">
    <inertial>
      <origin xyz="0.12 0 -0.01" rpy="0 -0.3 0"/>
      <mass value="2.1"/>
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.013" iyz="0" izz="0.012"/>
    </inertial>
  </link>
  <joint name="r_elbow" type="revolute">
    <parent link="r_upper"/>
    <child link="r_fore"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="40" velocity="3"/>
  </joint>
  <link name="r_fore">
    <inertial>
      <origin xyz="0.1 0 0.004" rpy="0 0 0.1"/>
      <mass value="1.1"/>
      <inertia ixx="0.0014" ixy="0" ixz="0" iyy="0.0058" iyz="0" izz="0.0052"/>
    </inertial>
  </link>
  <joint name="r_slide" type="prismatic">
    <parent link="r_fore"/>
    <child link="r_slider"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.05" upper="0.1" effort="100" velocity="0.5"/>
  </joint>
  <link name="r_slider">
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0003"/>
    </inertial>
  </link>
  <joint name="r_tool_fixed" type="fixed">
    <parent link="r_slider"/>
    <child link="right_tool"/>
    <origin xyz="0.06 0 0" rpy="0 0 0"/>
  </joint>
  <link name="right_tool"/>
</robot>
