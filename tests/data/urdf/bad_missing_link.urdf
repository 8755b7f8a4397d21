<?xml version="1.0"?>
<!-- Failure case: a joint names a child link that is not defined. -->
<robot name="bad_missing_link">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="upper_arm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
</robot>
