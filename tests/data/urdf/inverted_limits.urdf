<?xml version="1.0"?>
<!-- expect: kinema-refuses "joint 'elbow' has lower limit 1 above upper limit -1" -->
<!-- lower > upper: urdfdom takes it; no position satisfies such limits. -->
<robot name="inverted_limits">
  <link name="upper"/>
  <link name="lower"/>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="lower"/>
    <axis xyz="0 1 0"/>
    <limit lower="1" upper="-1" effort="1" velocity="1"/>
  </joint>
</robot>
