<?xml version="1.0"?>
<!-- package:// naming a package that is nowhere above this file. -->
<robot name="unknown_package">
  <link name="base">
    <visual><geometry><mesh filename="package://no_such_pkg_xyz/meshes/wedge.stl"/></geometry></visual>
  </link>
</robot>
