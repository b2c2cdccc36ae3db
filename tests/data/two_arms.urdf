<?xml version="1.0"?>
<!-- Two 6R arms on a common world link: the arms of manipulability.multibody.library
     two_arm_box (axes TWO_ARM_AXES, offsets TWO_ARM_OFFSETS, bases at x = -0.6 and
     x = +0.6, the second turned by pi about z). Written for the test suite. -->
<robot name="two_arms">
  <link name="world"/>
  <link name="arm1_base"/>
  <link name="arm1l1"/>
  <link name="arm1l2"/>
  <link name="arm1l3"/>
  <link name="arm1l4"/>
  <link name="arm1l5"/>
  <link name="arm1l6"/>
  <link name="arm1_tool"/>
  <link name="arm2_base"/>
  <link name="arm2l1"/>
  <link name="arm2l2"/>
  <link name="arm2l3"/>
  <link name="arm2l4"/>
  <link name="arm2l5"/>
  <link name="arm2l6"/>
  <link name="arm2_tool"/>
  <joint name="arm1_mount" type="fixed">
    <parent link="world"/>
    <child link="arm1_base"/>
    <origin xyz="-0.6 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="arm1j1" type="revolute">
    <parent link="arm1_base"/>
    <child link="arm1l1"/>
    <origin xyz="0.0 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1" upper="3.1" effort="40" velocity="2.0"/>
  </joint>
  <joint name="arm1j2" type="revolute">
    <parent link="arm1l1"/>
    <child link="arm1l2"/>
    <origin xyz="0.0 0.0 0.3"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="3.1" effort="40" velocity="2.0"/>
  </joint>
  <joint name="arm1j3" type="revolute">
    <parent link="arm1l2"/>
    <child link="arm1l3"/>
    <origin xyz="0.45 0.0 0.0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="3.1" effort="40" velocity="2.0"/>
  </joint>
  <joint name="arm1j4" type="revolute">
    <parent link="arm1l3"/>
    <child link="arm1l4"/>
    <origin xyz="0.2 0.0 0.0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.1" upper="3.1" effort="10" velocity="3.0"/>
  </joint>
  <joint name="arm1j5" type="revolute">
    <parent link="arm1l4"/>
    <child link="arm1l5"/>
    <origin xyz="0.2 0.0 0.0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="3.1" effort="10" velocity="3.0"/>
  </joint>
  <joint name="arm1j6" type="revolute">
    <parent link="arm1l5"/>
    <child link="arm1l6"/>
    <origin xyz="0.08 0.0 0.0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.1" upper="3.1" effort="10" velocity="3.0"/>
  </joint>
  <joint name="arm1_flange" type="fixed">
    <parent link="arm1l6"/>
    <child link="arm1_tool"/>
    <origin xyz="0.1 0 0"/>
  </joint>
  <joint name="arm2_mount" type="fixed">
    <parent link="world"/>
    <child link="arm2_base"/>
    <origin xyz="0.6 0 0" rpy="0 0 3.141592653589793"/>
  </joint>
  <joint name="arm2j1" type="revolute">
    <parent link="arm2_base"/>
    <child link="arm2l1"/>
    <origin xyz="0.0 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1" upper="3.1" effort="40" velocity="2.0"/>
  </joint>
  <joint name="arm2j2" type="revolute">
    <parent link="arm2l1"/>
    <child link="arm2l2"/>
    <origin xyz="0.0 0.0 0.3"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="3.1" effort="40" velocity="2.0"/>
  </joint>
  <joint name="arm2j3" type="revolute">
    <parent link="arm2l2"/>
    <child link="arm2l3"/>
    <origin xyz="0.45 0.0 0.0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="3.1" effort="40" velocity="2.0"/>
  </joint>
  <joint name="arm2j4" type="revolute">
    <parent link="arm2l3"/>
    <child link="arm2l4"/>
    <origin xyz="0.2 0.0 0.0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.1" upper="3.1" effort="10" velocity="3.0"/>
  </joint>
  <joint name="arm2j5" type="revolute">
    <parent link="arm2l4"/>
    <child link="arm2l5"/>
    <origin xyz="0.2 0.0 0.0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="3.1" effort="10" velocity="3.0"/>
  </joint>
  <joint name="arm2j6" type="revolute">
    <parent link="arm2l5"/>
    <child link="arm2l6"/>
    <origin xyz="0.08 0.0 0.0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.1" upper="3.1" effort="10" velocity="3.0"/>
  </joint>
  <joint name="arm2_flange" type="fixed">
    <parent link="arm2l6"/>
    <child link="arm2_tool"/>
    <origin xyz="0.1 0 0"/>
  </joint>
</robot>
