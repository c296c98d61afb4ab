<?xml version="1.0"?>
<!-- expect: kinema-refuses "joint 'moving' (revolute) has a zero axis" -->
<!-- A revolute joint with a zero axis: urdfdom takes it, but such a joint has no direction to move in. -->
<robot name="revolute_zero_axis">
  <link name="base"/>
  <link name="body"/>
  <joint name="moving" type="revolute">
    <parent link="base"/><child link="body"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="0 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
