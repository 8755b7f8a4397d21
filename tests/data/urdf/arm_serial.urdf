<?xml version="1.0"?>
<!-- mdyn test arm (serial, 5 moving joints): rotated inertial origins, fixed
     joints on the chain and off it, a link without <inertial>, a continuous
     joint, a general joint axis, limits, damping and friction.
     Written for mdyn's tests; the numbers are made up but physically valid. -->
<robot name="arm_serial">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.015"/>
    </inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.12" rpy="0 0 0.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="120" velocity="2.5"/>
    <dynamics damping="0.5" friction="1.2"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.01 -0.02 0.06" rpy="0.4 -0.2 1.1"/>
      <mass value="2.5"/>
      <inertia ixx="0.012" ixy="0.001" ixz="-0.0005" iyy="0.015" iyz="0.0008" izz="0.009"/>
    </inertial>
  </link>
  <joint name="j2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.03 0.05 0.10" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.8" upper="1.9" effort="100" velocity="2.0"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.18 0.01 -0.02" rpy="-0.3 0.5 0.2"/>
      <mass value="4.2"/>
      <inertia ixx="0.02" ixy="-0.002" ixz="0.001" iyy="0.09" iyz="0.0" izz="0.085"/>
    </inertial>
  </link>
  <!-- A sensor bolted to link 2, off the chain: welded into body j2. -->
  <joint name="sensor_mount" type="fixed">
    <parent link="link2"/>
    <child link="sensor"/>
    <origin xyz="0.1 0.04 0.03" rpy="0.2 0.1 -0.4"/>
  </joint>
  <link name="sensor">
    <inertial>
      <origin xyz="0.005 0 0.01" rpy="0.7 0 0"/>
      <mass value="0.35"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0005"/>
    </inertial>
  </link>
  <!-- A fixed joint on the chain with a rotation: flange carries mass. -->
  <joint name="elbow_flange" type="fixed">
    <parent link="link2"/>
    <child link="flange"/>
    <origin xyz="0.36 0 0" rpy="0 -0.25 0.1"/>
  </joint>
  <link name="flange">
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 1.5707963267948966 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.0015"/>
    </inertial>
  </link>
  <joint name="j3" type="revolute">
    <parent link="flange"/>
    <child link="link3"/>
    <origin xyz="0.04 0 0.01" rpy="0 0 0"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-2.5" upper="2.5" effort="60" velocity="3.0"/>
    <dynamics damping="0.2"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.15 0.0 0.01" rpy="0.1 0.2 0.3"/>
      <mass value="1.9"/>
      <inertia ixx="0.004" ixy="0.0002" ixz="0" iyy="0.03" iyz="-0.0001" izz="0.029"/>
    </inertial>
  </link>
  <joint name="j4" type="continuous">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.30 0 0" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="20" velocity="4.0"/>
  </joint>
  <!-- No <inertial>: the wrist body is carried by the fixed tool below. -->
  <link name="link4"/>
  <joint name="j5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.08" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.0" upper="3.0" effort="15" velocity="4.5"/>
    <dynamics friction="0.3"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="0 0.01 0.03" rpy="0 0 0.6"/>
      <mass value="0.6"/>
      <inertia ixx="0.0008" ixy="0" ixz="0" iyy="0.0007" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="link5"/>
    <child link="tool"/>
    <origin xyz="0 0 0.09" rpy="0.5 0 0.785"/>
  </joint>
  <link name="tool">
    <inertial>
      <origin xyz="0 0 0.04" rpy="0.3 0.3 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0006" ixy="0.00005" ixz="0" iyy="0.0006" iyz="0" izz="0.0003"/>
    </inertial>
  </link>
</robot>
