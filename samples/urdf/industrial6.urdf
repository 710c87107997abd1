<?xml version="1.0"?>
<!-- A 6R industrial arm for autocal's tests, in the style of a large
     shoulder-offset robot (KUKA/ABB-like): shoulder offset 0.025 m, upper arm
     0.455 m, elbow offset 0.035 m, forearm 0.42 m, and an offset wrist (joint
     5's axis misses joint 4's by 0.012 m), with the joint frames and axes as
     such descriptions write them (axes along y and x, a tilted base, negative
     axes). Kinematics only. -->
<robot name="industrial6">
  <link name="world"/>
  <link name="base_link"/>
  <link name="link_1"/>
  <link name="link_2"/>
  <link name="link_3"/>
  <link name="link_4"/>
  <link name="link_5"/>
  <link name="link_6"/>
  <link name="flange"/>
  <joint name="base_mount" type="fixed">
    <parent link="world"/><child link="base_link"/>
    <origin xyz="0.1 -0.05 0.02" rpy="0.01 -0.02 0.4"/>
  </joint>
  <joint name="joint_a1" type="revolute">
    <parent link="base_link"/><child link="link_1"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/><axis xyz="0 0 -1"/>
    <limit lower="-2.967" upper="2.967" effort="0" velocity="2.1"/>
  </joint>
  <joint name="joint_a2" type="revolute">
    <parent link="link_1"/><child link="link_2"/>
    <origin xyz="0.025 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3.316" upper="0.785" effort="0" velocity="2.1"/>
  </joint>
  <joint name="joint_a3" type="revolute">
    <parent link="link_2"/><child link="link_3"/>
    <origin xyz="0.455 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.094" upper="2.722" effort="0" velocity="2.1"/>
  </joint>
  <joint name="joint_a4" type="revolute">
    <parent link="link_3"/><child link="link_4"/>
    <origin xyz="0 0 0.035" rpy="0 0 0"/><axis xyz="-1 0 0"/>
    <limit lower="-3.228" upper="3.228" effort="0" velocity="4.0"/>
  </joint>
  <joint name="joint_a5" type="revolute">
    <parent link="link_4"/><child link="link_5"/>
    <origin xyz="0.42 0.012 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.094" upper="2.094" effort="0" velocity="4.0"/>
  </joint>
  <joint name="joint_a6" type="revolute">
    <parent link="link_5"/><child link="link_6"/>
    <origin xyz="0.08 0 0" rpy="0 0 0"/><axis xyz="-1 0 0"/>
    <limit lower="-6.108" upper="6.108" effort="0" velocity="6.0"/>
  </joint>
  <joint name="flange_joint" type="fixed">
    <parent link="link_6"/><child link="flange"/>
    <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>
</robot>
