<?xml version="1.0"?>
<!-- Failure case: a floating joint on the base-tip path. -->
<robot name="bad_floating">
  <link name="base"/>
  <link name="body"/>
  <link name="arm"/>
  <joint name="free_flyer" type="floating">
    <parent link="base"/>
    <child link="body"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <parent link="body"/>
    <child link="arm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
</robot>
