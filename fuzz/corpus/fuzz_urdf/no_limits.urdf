<?xml version="1.0"?>
<!-- Valid XML, invalid URDF: a revolute joint needs a <limit>. -->
<robot name="no_limits">
  <link name="base"/>
  <link name="arm"/>
  <joint name="j" type="revolute">
    <parent link="base"/>
    <child link="arm"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
