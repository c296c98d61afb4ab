<?xml version="1.0"?>
<!-- expect: kinema-refuses "joint 'moving' (revolute) has an <axis> without xyz" -->
<!-- An <axis/> without xyz on a revolute joint: urdfdom then has a zero axis. -->
<robot name="axis_without_xyz">
  <link name="base"/>
  <link name="body"/>
  <joint name="moving" type="revolute">
    <parent link="base"/><child link="body"/>
    <axis/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
