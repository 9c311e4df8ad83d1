<?xml version="1.0"?>
<!-- Broken on purpose: the <link> on line 5 is never closed. -->
<robot name="broken">
  <link name="base"/>
  <link name="arm">
  <joint name="j" type="fixed">
    <parent link="base"/>
    <child link="arm"/>
  </joint>
</robot>
