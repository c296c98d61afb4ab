<?xml version="1.0"?>
<!-- expect: both -->
<!-- Mimic joints with a multiplier and offset, and one naming a joint the file lacks (urdfdom
     takes it as written; so does kinema, recording it). -->
<robot name="mimic">
  <link name="palm"/>
  <link name="left"/>
  <link name="right"/>
  <link name="thumb"/>
  <joint name="left_knuckle" type="revolute">
    <parent link="palm"/><child link="left"/>
    <origin xyz="0 0.03 0.05" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.8" effort="1" velocity="1"/>
  </joint>
  <joint name="right_knuckle" type="revolute">
    <parent link="palm"/><child link="right"/>
    <origin xyz="0 -0.03 0.05" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0" effort="1" velocity="1"/>
    <mimic joint="left_knuckle" multiplier="-1" offset="0.01"/>
  </joint>
  <joint name="thumb_knuckle" type="continuous">
    <parent link="palm"/><child link="thumb"/>
    <origin xyz="0.03 0 0.02" rpy="0.3 0.2 0.1"/>
    <axis xyz="0 1 0"/>
    <mimic joint="no_such_joint" multiplier="0.5"/>
  </joint>
</robot>
