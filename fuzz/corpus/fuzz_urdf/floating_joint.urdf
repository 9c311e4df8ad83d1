<?xml version="1.0"?>
<!-- A floating joint: valid URDF, unsupported by manipcd. -->
<robot name="floating">
  <link name="world"/>
  <link name="body"/>
  <joint name="free" type="floating">
    <parent link="world"/>
    <child link="body"/>
  </joint>
</robot>
