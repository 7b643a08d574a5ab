<?xml version="1.0"?>
<!-- A user arm for the tests: arbitrary origins and axes, a continuous, a prismatic and fixed
     joints, and a side branch (the camera) that is not on the way to the tip. -->
<robot name="user_arm">
  <link name="root"/>
  <link name="l1"/>
  <link name="l2"/>
  <link name="l3"/>
  <link name="l4"/>
  <link name="flange"/>
  <link name="tip"/>
  <link name="camera"/>
  <joint name="j1" type="revolute">
    <parent link="root"/><child link="l1"/>
    <origin xyz="0.01 -0.02 0.15" rpy="0.1 -0.2 0.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="10" velocity="1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0.0 0.05 0.2" rpy="1.5707963 0 0"/>
    <axis xyz="0.3 0.9 -0.2"/>
    <limit lower="-1.5" upper="1.8" effort="10" velocity="1"/>
  </joint>
  <joint name="j3" type="prismatic">
    <parent link="l2"/><child link="l3"/>
    <origin xyz="0.3 0 0" rpy="0 0.4 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.05" upper="0.25" effort="10" velocity="1"/>
  </joint>
  <joint name="j4" type="continuous">
    <parent link="l3"/><child link="l4"/>
    <origin xyz="0.1 0.02 -0.03" rpy="-0.5 0.2 1.0"/>
    <axis xyz="0 -1 0"/>
  </joint>
  <joint name="flange_fixed" type="fixed">
    <parent link="l4"/><child link="flange"/>
    <origin xyz="0.05 0 0.01" rpy="0 0 0.7"/>
  </joint>
  <joint name="j5" type="revolute">
    <parent link="flange"/><child link="tip"/>
    <origin xyz="0 0 0.08" rpy="0.3 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/>
  </joint>
  <joint name="camera_mount" type="fixed">
    <parent link="l1"/><child link="camera"/>
    <origin xyz="0 0.1 0" rpy="0 0 0"/>
  </joint>
</robot>
