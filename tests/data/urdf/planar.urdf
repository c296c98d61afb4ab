<?xml version="1.0"?>
<!-- expect: kinema-refuses "joint 'slider' is planar, which kinema does not model" -->
<!-- A planar joint: urdfdom reads it; kinema's skeleton has no planar articulation. -->
<robot name="planar">
  <link name="floor"/>
  <link name="puck"/>
  <joint name="slider" type="planar">
    <parent link="floor"/><child link="puck"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
