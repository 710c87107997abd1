<?xml version="1.0"?>
<robot name="bad">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="tip"/>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="tip"/><origin xyz="0.3 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="back" type="fixed"><parent link="tip"/><child link="l2"/></joint>
</robot>
