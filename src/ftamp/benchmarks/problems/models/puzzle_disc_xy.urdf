<?xml version="1.0"?>
<!-- A planar disc robot for the puzzle problems (puzzle_*.yaml): two prismatic joints x, y (the
     rai scenes' transXY joint) and a cylinder link "ego" whose centre is the gripper frame.
     Radius and height: the scene's (radius 0.2 m, height 0.2 m, the 4.2 x 4.2 m walled floor);
     the joint limits are the scene's, +-1.8 m. -->
<robot name="puzzle_disc_xy">
  <link name="base"/>
  <link name="slider_x"/>
  <link name="ego">
    <visual><geometry><cylinder radius="0.2" length="0.2"/></geometry></visual>
    <collision><geometry><cylinder radius="0.2" length="0.2"/></geometry></collision>
  </link>
  <joint name="x" type="prismatic">
    <parent link="base"/><child link="slider_x"/>
    <axis xyz="1 0 0"/><limit lower="-1.8" upper="1.8" effort="10" velocity="1"/>
  </joint>
  <joint name="y" type="prismatic">
    <parent link="slider_x"/><child link="ego"/>
    <axis xyz="0 1 0"/><limit lower="-1.8" upper="1.8" effort="10" velocity="1"/>
  </joint>
</robot>
