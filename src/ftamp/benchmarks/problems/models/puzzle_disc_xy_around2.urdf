<?xml version="1.0"?>
<!-- A planar disc robot for the puzzle problems (puzzle_*.yaml): two prismatic joints x, y (the
     rai scenes' transXY joint) and a cylinder link "ego" whose centre is the gripper frame.
     Radius and height: the scene's (radius 0.15 m, height 0.1 m: around2, on its 2 x 2 m table);
     the joint limits are the scene's, +-1.0 m. -->
<robot name="puzzle_disc_xy_small">
  <link name="base"/>
  <link name="slider_x"/>
  <link name="ego">
    <visual><geometry><cylinder radius="0.15" length="0.1"/></geometry></visual>
    <collision><geometry><cylinder radius="0.15" length="0.1"/></geometry></collision>
  </link>
  <joint name="x" type="prismatic">
    <parent link="base"/><child link="slider_x"/>
    <axis xyz="1 0 0"/><limit lower="-1.0" upper="1.0" effort="10" velocity="1"/>
  </joint>
  <joint name="y" type="prismatic">
    <parent link="slider_x"/><child link="ego"/>
    <axis xyz="0 1 0"/><limit lower="-1.0" upper="1.0" effort="10" velocity="1"/>
  </joint>
</robot>
