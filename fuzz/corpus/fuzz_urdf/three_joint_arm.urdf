<?xml version="1.0"?>
<!-- A test arm with every supported joint type: continuous, prismatic, revolute and fixed, and a
     geometry-free side branch. Sizes in metres. Collision links: base, upper, slider, fore, tool.
     The marker branch is listed first so that sibling order follows the file. -->
<robot name="three_joint_arm">
  <link name="base">
    <collision><origin xyz="0 0 0.05"/><geometry><box size="0.2 0.2 0.1"/></geometry></collision>
  </link>
  <link name="marker"/>
  <link name="upper">
    <collision><origin xyz="0 0 0.1"/><geometry><box size="0.1 0.1 0.2"/></geometry></collision>
  </link>
  <link name="slider">
    <collision><origin xyz="0.05 0 0"/><geometry><cylinder radius="0.03" length="0.1"/></geometry></collision>
  </link>
  <link name="fore">
    <collision><origin xyz="0.1 0 0"/><geometry><box size="0.2 0.04 0.04"/></geometry></collision>
  </link>
  <link name="tool">
    <collision><origin xyz="0.02 0 0"/><geometry><sphere radius="0.02"/></geometry></collision>
  </link>
  <joint name="marker_joint" type="fixed">
    <parent link="base"/>
    <child link="marker"/>
    <origin xyz="0.1 0.1 0" rpy="0 0 0.5"/>
  </joint>
  <joint name="yaw" type="continuous">
    <parent link="base"/>
    <child link="upper"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="0 0 2"/>
  </joint>
  <!-- The slider frame is rotated so that the prismatic axis (its x) points up in upper. -->
  <joint name="slide" type="prismatic">
    <parent link="upper"/>
    <child link="slider"/>
    <origin xyz="0 0 0.2" rpy="0 -1.5707963267948966 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.1" upper="0.2" effort="1" velocity="1"/>
  </joint>
  <joint name="pitch" type="revolute">
    <parent link="slider"/>
    <child link="fore"/>
    <origin xyz="0.1 0 0" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="fore"/>
    <child link="tool"/>
    <origin xyz="0.2 0 0"/>
  </joint>
</robot>
