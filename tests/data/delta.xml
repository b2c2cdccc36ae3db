<!-- The Delta robot of manipulability.multibody.library delta_robot (base radius 0.2,
     platform radius 0.05, upper arm 0.3, forearm 0.8, parallelograms as two rods with
     ball joints at both ends): arm hinges actuated, leg 1's left rod carries the
     platform, every other rod end is closed by a connect equality between two sites.
     Written for the test suite. -->
<mujoco model="delta">
  <compiler angle="radian"/>
  <default>
    <geom type="sphere" size="0.01" mass="0.05" contype="0" conaffinity="0"/>
  </default>
  <worldbody>
    <body name="arm1" pos="0.2 0.0 0.0" quat="1.0 0.0 0.0 0.0">
      <joint name="a1" type="hinge" axis="0 1 0" range="-1.5 1.5"/>
      <geom/>
      <body name="rod1l" pos="0.3 -0.03 0.0">
        <joint name="e1l" type="ball"/>
        <geom/>
        <body name="w1l_frame" pos="0 0 -0.8">
          <joint name="w1l" type="ball"/>
          <geom/>
          <body name="platform" pos="-0.05 0.03 0.0" quat="1.0 0.0 0.0 -0.0">
            <geom/>
            <site name="centre"/>
            <site name="pw1r" pos="0.05 0.03 0.0"/>
            <site name="pw2l" pos="0.000980762113533 0.058301270189222 0.0"/>
            <site name="pw2r" pos="-0.050980762113533 0.028301270189222 0.0"/>
            <site name="pw3l" pos="-0.050980762113533 -0.028301270189222 0.0"/>
            <site name="pw3r" pos="0.000980762113533 -0.058301270189222 0.0"/>
          </body>
        </body>
      </body>
      <body name="rod1r" pos="0.3 0.03 0.0">
        <joint name="e1r" type="ball"/>
        <geom/>
        <site name="rw1r" pos="0 0 -0.8"/>
      </body>
    </body>
    <body name="arm2" pos="-0.1 0.173205080756888 0.0" quat="0.5 0.0 0.0 0.866025403784438">
      <joint name="a2" type="hinge" axis="0 1 0" range="-1.5 1.5"/>
      <geom/>
      <body name="rod2l" pos="0.3 -0.03 0.0">
        <joint name="e2l" type="ball"/>
        <geom/>
        <site name="rw2l" pos="0 0 -0.8"/>
      </body>
      <body name="rod2r" pos="0.3 0.03 0.0">
        <joint name="e2r" type="ball"/>
        <geom/>
        <site name="rw2r" pos="0 0 -0.8"/>
      </body>
    </body>
    <body name="arm3" pos="-0.1 -0.173205080756888 0.0" quat="-0.5 0.0 0.0 0.866025403784439">
      <joint name="a3" type="hinge" axis="0 1 0" range="-1.5 1.5"/>
      <geom/>
      <body name="rod3l" pos="0.3 -0.03 0.0">
        <joint name="e3l" type="ball"/>
        <geom/>
        <site name="rw3l" pos="0 0 -0.8"/>
      </body>
      <body name="rod3r" pos="0.3 0.03 0.0">
        <joint name="e3r" type="ball"/>
        <geom/>
        <site name="rw3r" pos="0 0 -0.8"/>
      </body>
    </body>
  </worldbody>
  <equality>
    <connect name="w1r" site1="pw1r" site2="rw1r"/>
    <connect name="w2l" site1="pw2l" site2="rw2l"/>
    <connect name="w2r" site1="pw2r" site2="rw2r"/>
    <connect name="w3l" site1="pw3l" site2="rw3l"/>
    <connect name="w3r" site1="pw3r" site2="rw3r"/>
  </equality>
  <actuator>
    <motor joint="a1" forcerange="-20 20" forcelimited="true"/>
    <motor joint="a2" forcerange="-20 20" forcelimited="true"/>
    <motor joint="a3" forcerange="-20 20" forcelimited="true"/>
  </actuator>
</mujoco>
