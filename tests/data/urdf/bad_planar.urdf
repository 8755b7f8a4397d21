<?xml version="1.0"?>
<!-- Failure case: a planar joint on the base-tip path. -->
<robot name="bad_planar">
  <link name="base"/>
  <link name="slider"/>
  <joint name="table" type="planar">
    <parent link="base"/>
    <child link="slider"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
