<?xml version="1.0"?>
<!-- No <collision> anywhere: the loader fits the OBBs to the visual meshes. -->
<robot name="visual_only">
  <link name="base">
    <visual>
      <origin xyz="0 0 0.01" rpy="0 0 0.3"/>
      <geometry><mesh filename="meshes/wedge.stl"/></geometry>
    </visual>
  </link>
  <link name="arm">
    <visual><geometry><mesh filename="meshes/wedge.stl" scale="1 1 3"/></geometry></visual>
  </link>
  <joint name="j" type="revolute">
    <parent link="base"/>
    <child link="arm"/>
    <origin xyz="0 0 0.05"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
