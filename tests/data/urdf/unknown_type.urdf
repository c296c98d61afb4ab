<?xml version="1.0"?>
<!-- expect: both-refuse "joint 'twist' has the unknown type 'screw'" -->
<robot name="unknown_type">
  <link name="a"/>
  <link name="b"/>
  <joint name="twist" type="screw"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
</robot>
