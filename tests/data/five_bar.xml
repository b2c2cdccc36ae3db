<!-- A planar five-bar linkage (RRRRR): the mechanism of manipulability.multibody.library
     five_bar (base 1, proximal 1, distal 1.2), the loop closed at the end point P by a
     connect equality between two sites; base joints actuated. Written for the test
     suite. -->
<mujoco model="five-bar">
  <compiler angle="radian"/>
  <default>
    <geom type="sphere" size="0.02" mass="0.1" contype="0" conaffinity="0"/>
    <joint type="hinge" axis="0 0 1"/>
  </default>
  <worldbody>
    <body name="prox1" pos="-0.5 0 0">
      <joint name="q1" range="-3 3"/>
      <geom/>
      <body name="dist1" pos="1 0 0">
        <joint name="q2"/>
        <geom/>
        <site name="P1" pos="1.2 0 0"/>
      </body>
    </body>
    <body name="prox2" pos="0.5 0 0">
      <joint name="q3" range="-3 3"/>
      <geom/>
      <body name="dist2" pos="1 0 0">
        <joint name="q4"/>
        <geom/>
        <site name="P2" pos="1.2 0 0"/>
      </body>
    </body>
  </worldbody>
  <equality>
    <connect name="P" site1="P1" site2="P2"/>
  </equality>
  <actuator>
    <motor name="m1" joint="q1" gear="2" forcerange="-5 5" forcelimited="true"/>
    <motor name="m3" joint="q3" gear="2" forcerange="-4 6" forcelimited="true"/>
  </actuator>
</mujoco>
