<?xml version="1.0"?>
<!-- expect: kinema-refuses "joint 'moving' (continuous) has a zero axis" -->
<!-- A continuous joint with a zero axis: urdfdom takes it, but such a joint has no direction to move in. -->
<robot name="continuous_zero_axis">
  <link name="base"/>
  <link name="body"/>
  <joint name="moving" type="continuous">
    <parent link="base"/><child link="body"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="0 0 0"/>
    
  </joint>
</robot>
