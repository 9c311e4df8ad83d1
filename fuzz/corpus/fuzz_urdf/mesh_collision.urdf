<?xml version="1.0"?>
<!-- Collision geometry that is not a single box: a scaled, rotated mesh (wedge_link), two boxes
     (two_boxes), and a link whose visual mesh must not count because it has no <collision>
     (visual_only_link). -->
<robot name="mesh_collision">
  <link name="base">
    <collision><geometry><box size="0.1 0.1 0.02"/></geometry></collision>
  </link>
  <link name="wedge_link">
    <visual><geometry><mesh filename="meshes/wedge.stl"/></geometry></visual>
    <collision>
      <origin xyz="0.01 0.02 0.03" rpy="0.3 -0.2 0.7"/>
      <geometry><mesh filename="meshes/wedge.stl" scale="2 1 1.5"/></geometry>
    </collision>
  </link>
  <link name="two_boxes">
    <collision>
      <origin xyz="0 0 0.05"/>
      <geometry><box size="0.04 0.04 0.1"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.05 0 0.1" rpy="0 0.4 0"/>
      <geometry><box size="0.1 0.03 0.03"/></geometry>
    </collision>
  </link>
  <link name="visual_only_link">
    <visual><geometry><mesh filename="meshes/wedge.stl"/></geometry></visual>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="wedge_link"/>
    <origin xyz="0 0 0.01"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="wedge_link"/>
    <child link="two_boxes"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="two_boxes"/>
    <child link="visual_only_link"/>
    <origin xyz="0 0 0.2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
