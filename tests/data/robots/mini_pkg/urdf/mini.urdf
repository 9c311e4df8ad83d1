<?xml version="1.0"?>
<!-- package:// resolution: this file sits in mini_pkg/urdf/, its mesh in mini_pkg/meshes/. -->
<robot name="mini">
  <link name="base">
    <visual><geometry><mesh filename="package://mini_pkg/meshes/wedge.stl"/></geometry></visual>
    <collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision>
  </link>
</robot>
