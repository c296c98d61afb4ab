<?xml version="1.0"?>
<!-- expect: both -->
<!-- Everything urdfdom parses or skips that kinema ignores: geometry and materials, <dynamics>,
     <safety_controller>, <calibration>, <transmission> (whose <joint> is not a robot joint),
     <gazebo>, and a <mimic> (recorded). -->
<robot name="ignored_elements" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <link name="base">
    <visual><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.1" length="0.1"/></geometry><material name="grey"/></visual>
    <collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision>
  </link>
  <link name="arm">
    <inertial><origin xyz="0 0 0.2" rpy="0 0 0"/><mass value="2.25"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.01"/></inertial>
    <visual><geometry><mesh filename="package://nowhere/arm.dae" scale="1 1 1"/></geometry></visual>
  </link>
  <link name="finger_a"/>
  <link name="finger_b"/>
  <joint name="lift" type="continuous">
    <parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="5" velocity="2"/>
    <dynamics damping="0.7" friction="0.1"/>
    <safety_controller k_velocity="10" k_position="15" soft_lower_limit="-2" soft_upper_limit="2"/>
    <calibration rising="0.1" falling="-0.1"/>
  </joint>
  <joint name="finger_a_slide" type="prismatic">
    <parent link="arm"/><child link="finger_a"/>
    <origin xyz="0 0.02 0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
    <safety_controller k_velocity="1"/>
  </joint>
  <joint name="finger_b_slide" type="prismatic">
    <parent link="arm"/><child link="finger_b"/>
    <origin xyz="0 -0.02 0.4" rpy="0 0 3.141592653589793"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
    <mimic joint="finger_a_slide"/>
  </joint>
  <transmission name="lift_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="lift"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="lift_motor"><mechanicalReduction>50</mechanicalReduction></actuator>
  </transmission>
  <gazebo reference="arm"><material>Gazebo/Grey</material><selfCollide>true</selfCollide></gazebo>
  <gazebo><plugin name="control" filename="libgazebo_ros_control.so"/></gazebo>
</robot>
