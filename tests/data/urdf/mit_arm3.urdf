<?xml version="1.0"?>
<!-- The 3-DOF MIT-mode arm of src/models/mit_arm3.c (mdyn's own design
     values, see there) as a URDF, for the Pinocchio reference and the test
     that the bundled model and the generated one agree. Armature is not a
     URDF field: give it on the command line (armature 0.00216 for every
     joint), see docs/models.md. -->
<robot name="mit_arm3">
  <link name="base"/>
  <joint name="base_yaw" type="revolute">
    <parent link="base"/>
    <child link="shoulder"/>
    <origin xyz="0 0 0.10" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" effort="17" velocity="30"/>
    <dynamics damping="0.02" friction="0.1"/>
  </joint>
  <link name="shoulder">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="0.60"/>
      <inertia ixx="8.0e-4" ixy="0" ixz="0" iyy="8.0e-4" iyz="0" izz="6.0e-4"/>
    </inertial>
  </link>
  <joint name="shoulder_pitch" type="revolute">
    <parent link="shoulder"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" effort="17" velocity="30"/>
    <dynamics damping="0.02" friction="0.1"/>
  </joint>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0.20 0 0" rpy="0 0 0"/>
      <mass value="0.80"/>
      <inertia ixx="6.0e-4" ixy="0" ixz="0" iyy="4.0e-3" iyz="0" izz="4.0e-3"/>
    </inertial>
  </link>
  <joint name="elbow_pitch" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" effort="17" velocity="30"/>
    <dynamics damping="0.02" friction="0.1"/>
  </joint>
  <link name="forearm">
    <inertial>
      <origin xyz="0.12 0 0" rpy="0 0 0"/>
      <mass value="0.30"/>
      <inertia ixx="2.0e-4" ixy="0" ixz="0" iyy="1.2e-3" iyz="0" izz="1.2e-3"/>
    </inertial>
  </link>
</robot>
