<?xml version="1.0"?>
<!-- expect: both-refuse "link 'b' is the child of both 'j' and 'k'" -->
<!-- A link that is the child of two joints: not a tree. -->
<robot name="two_parents">
  <link name="a"/>
  <link name="b"/>
  <link name="c"/>
  <joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>
  <joint name="k" type="fixed"><parent link="c"/><child link="b"/></joint>
</robot>
