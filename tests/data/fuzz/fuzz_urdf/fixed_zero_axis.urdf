<?xml version="1.0"?>
<!-- expect: both -->
<!-- Fixed joints with the axes real robot descriptions write: "0 0 0", and even a malformed one,
     which urdfdom never reads for a fixed joint. -->
<robot name="fixed_zero_axis">
  <link name="base"/>
  <link name="upper"><inertial><origin xyz="0 0 0.15"/><mass value="1.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.001"/></inertial></link>
  <link name="tool"/>
  <link name="camera"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1" rpy="0.1 -0.2 0.3"/>
    <axis xyz="0 1 1"/>
    <limit lower="-1.5" upper="2" effort="10" velocity="1"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="upper"/><child link="tool"/>
    <origin xyz="0 0 0.3" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 0 0"/>
  </joint>
  <joint name="camera_mount" type="fixed">
    <parent link="upper"/><child link="camera"/>
    <origin xyz="0.05 0 0.2" rpy="-1.2 0 0.4"/>
    <axis xyz="0 0"/>
  </joint>
</robot>
