<?xml version="1.0"?>
<!-- A planar disc robot that also turns (the rai scene's transXYPhi joint), for puzzle_sofa.yaml:
     prismatic x, y (+-1.5 m) and a revolute phi about z (+-4 rad), the scene's limits, and a
     cylinder link "ego" of radius 0.15 m and height 0.1 m whose centre is the gripper frame. -->
<robot name="puzzle_disc_xyphi">
  <link name="base"/>
  <link name="slider_x"/>
  <link name="slider_y"/>
  <link name="ego">
    <visual><geometry><cylinder radius="0.15" length="0.1"/></geometry></visual>
    <collision><geometry><cylinder radius="0.15" length="0.1"/></geometry></collision>
  </link>
  <joint name="x" type="prismatic">
    <parent link="base"/><child link="slider_x"/>
    <axis xyz="1 0 0"/><limit lower="-1.5" upper="1.5" effort="10" velocity="1"/>
  </joint>
  <joint name="y" type="prismatic">
    <parent link="slider_x"/><child link="slider_y"/>
    <axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" effort="10" velocity="1"/>
  </joint>
  <joint name="phi" type="revolute">
    <parent link="slider_y"/><child link="ego"/>
    <axis xyz="0 0 1"/><limit lower="-4.0" upper="4.0" effort="10" velocity="1"/>
  </joint>
</robot>
