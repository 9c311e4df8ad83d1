<?xml version="1.0"?>
<!-- References a mesh that does not exist. -->
<robot name="missing_mesh">
  <link name="base">
    <visual><geometry><mesh filename="meshes/does_not_exist.stl"/></geometry></visual>
    <collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision>
  </link>
</robot>
