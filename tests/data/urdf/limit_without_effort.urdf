<?xml version="1.0"?>
<!-- expect: urdfdom-refuses -->
<!-- A <limit> without effort and velocity, and a prismatic joint without <limit>: urdfdom refuses
     both; kinematics needs neither, so kinema reads the file (prismatic unlimited). -->
<robot name="limit_without_effort">
  <link name="base"/>
  <link name="arm"/>
  <link name="slide"/>
  <joint name="swing" type="revolute">
    <parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2" upper="2"/>
  </joint>
  <joint name="extend" type="prismatic">
    <parent link="arm"/><child link="slide"/>
    <origin xyz="0.3 0 0"/>
    <axis xyz="1 0 0"/>
  </joint>
</robot>
