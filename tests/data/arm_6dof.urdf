<?xml version="1.0"?>
<!-- A 6-DOF test arm for the manipulability test suite: five revolute/continuous
     joints and one prismatic joint, fixed joints between them, non-trivial origins
     (xyz and rpy), non-axis-aligned and non-unit joint axes, and a side branch
     (a camera) that is not on the base-to-tool chain. -->
<robot name="arm_6dof">
  <link name="world"/>
  <link name="base_link"/>
  <link name="shoulder"/>
  <link name="upper_arm"/>
  <link name="slider"/>
  <link name="forearm_mount"/>
  <link name="forearm"/>
  <link name="wrist1"/>
  <link name="wrist2"/>
  <link name="flange"/>
  <link name="tool0"/>
  <link name="camera"/>

  <joint name="world_to_base" type="fixed">
    <parent link="world"/>
    <child link="base_link"/>
    <origin xyz="0.1 -0.2 0.05" rpy="0 0 0.3"/>
  </joint>
  <joint name="shoulder_pan" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/>
  </joint>
  <joint name="shoulder_lift" type="revolute">
    <parent link="shoulder"/>
    <child link="upper_arm"/>
    <origin xyz="0.05 0.1 0.02" rpy="1.5707963267948966 0 0.2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/>
  </joint>
  <joint name="telescope" type="prismatic">
    <parent link="upper_arm"/>
    <child link="slider"/>
    <origin xyz="0.4 0 0.01" rpy="0.1 -0.2 0.3"/>
    <axis xyz="1 0.2 0"/>
    <limit lower="-0.2" upper="0.2" effort="10" velocity="1"/>
  </joint>
  <joint name="slider_to_mount" type="fixed">
    <parent link="slider"/>
    <child link="forearm_mount"/>
    <origin xyz="0.05 0 -0.03" rpy="0 0.5 0"/>
  </joint>
  <joint name="elbow" type="continuous">
    <parent link="forearm_mount"/>
    <child link="forearm"/>
    <origin xyz="0.1 0.02 0" rpy="-0.4 0 0.7"/>
    <axis xyz="0 0.6 0.8"/>
  </joint>
  <joint name="wrist_1" type="revolute">
    <parent link="forearm"/>
    <child link="wrist1"/>
    <origin xyz="0.35 0 0" rpy="0 0 -1.2"/>
    <axis xyz="2 0 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/>
  </joint>
  <joint name="wrist_2" type="revolute">
    <parent link="wrist1"/>
    <child link="wrist2"/>
    <origin xyz="0 0.08 0.05" rpy="0.3 0.2 0.1"/>
    <axis xyz="0.3 -0.4 0.866"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/>
  </joint>
  <joint name="wrist2_to_flange" type="fixed">
    <parent link="wrist2"/>
    <child link="flange"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
  </joint>
  <joint name="flange_to_tool" type="fixed">
    <parent link="flange"/>
    <child link="tool0"/>
    <origin xyz="0.02 -0.01 0.12" rpy="0.7 -0.3 1.1"/>
  </joint>
  <joint name="camera_mount" type="fixed">
    <parent link="forearm"/>
    <child link="camera"/>
    <origin xyz="0.1 0 0.1" rpy="0 0 0"/>
  </joint>
</robot>
