<?xml version="1.0"?>
<!-- expect: both -->
<!-- A floating base with a zero axis (ignored for floating joints) carrying a wheel. -->
<robot name="floating_zero_axis">
  <link name="world"/>
  <link name="body"><inertial><origin xyz="0.01 0.02 0.03"/><mass value="12"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="wheel"/>
  <joint name="base_free" type="floating">
    <parent link="world"/><child link="body"/>
    <origin xyz="0 0 0.5" rpy="0 0 0.7"/>
    <axis xyz="0 0 0"/>
  </joint>
  <joint name="wheel_spin" type="continuous">
    <parent link="body"/><child link="wheel"/>
    <origin xyz="0.2 -0.15 -0.1" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 -3"/>
  </joint>
</robot>
