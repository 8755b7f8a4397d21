<?xml version="1.0"?>
<!-- Failure case: malformed XML (the <link> of line 5 is never closed). -->
<robot name="bad_malformed">
  <link name="base"/>
  <link name="a">
    <inertial>
      <mass value="1"/>
    </inertial>
</robot>
