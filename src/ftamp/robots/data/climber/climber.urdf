<?xml version="1.0"?>
<!-- ftamp "climber": an 8-DOF two-ended serial robot (thesis ch. 6, Banana). Either end can
     stand (be the anchor) or touch (be the effector). foot_a and foot_b are the contact points
     of the two ends, each with its z axis pointing into the robot (up when that end stands);
     each lies 15 mm beyond the capsule around its end link (a contact pad that is not
     collision geometry). Collision geometry: one cylinder of radius 4 cm per long link. -->
<robot name="climber">
  <link name="link0">
    <inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><origin xyz="0 0 0.0975"/><geometry><cylinder radius="0.04" length="0.085"/></geometry></collision>
    <visual><origin xyz="0 0 0.0975"/><geometry><cylinder radius="0.04" length="0.085"/></geometry></visual>
  </link>
  <link name="link1">
    <inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="link2">
    <inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><origin xyz="0 0 0.15"/><geometry><cylinder radius="0.04" length="0.3"/></geometry></collision>
    <visual><origin xyz="0 0 0.15"/><geometry><cylinder radius="0.04" length="0.3"/></geometry></visual>
  </link>
  <link name="link3">
    <inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><origin xyz="0 0 0.15"/><geometry><cylinder radius="0.04" length="0.3"/></geometry></collision>
    <visual><origin xyz="0 0 0.15"/><geometry><cylinder radius="0.04" length="0.3"/></geometry></visual>
  </link>
  <link name="link4">
    <inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><origin xyz="0 0 0.15"/><geometry><cylinder radius="0.04" length="0.3"/></geometry></collision>
    <visual><origin xyz="0 0 0.15"/><geometry><cylinder radius="0.04" length="0.3"/></geometry></visual>
  </link>
  <link name="link5">
    <inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><origin xyz="0 0 0.15"/><geometry><cylinder radius="0.04" length="0.3"/></geometry></collision>
    <visual><origin xyz="0 0 0.15"/><geometry><cylinder radius="0.04" length="0.3"/></geometry></visual>
  </link>
  <link name="link6">
    <inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><origin xyz="0 0 0.15"/><geometry><cylinder radius="0.04" length="0.3"/></geometry></collision>
    <visual><origin xyz="0 0 0.15"/><geometry><cylinder radius="0.04" length="0.3"/></geometry></visual>
  </link>
  <link name="link7">
    <inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="link8">
    <inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><origin xyz="0 0 -0.0175"/><geometry><cylinder radius="0.04" length="0.085"/></geometry></collision>
    <visual><origin xyz="0 0 -0.0175"/><geometry><cylinder radius="0.04" length="0.085"/></geometry></visual>
  </link>
  <joint name="j1" type="revolute"><parent link="link0"/><child link="link1"/><origin xyz="0 0 0.08"/><axis xyz="0 0 1"/><limit lower="-3.1416" upper="3.1416" effort="100" velocity="2.0"/></joint>
  <joint name="j2" type="revolute"><parent link="link1"/><child link="link2"/><origin xyz="0 0 0.06"/><axis xyz="0 1 0"/><limit lower="-2.6" upper="2.6" effort="100" velocity="2.0"/></joint>
  <joint name="j3" type="revolute"><parent link="link2"/><child link="link3"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-2.6" upper="2.6" effort="100" velocity="2.0"/></joint>
  <joint name="j4" type="revolute"><parent link="link3"/><child link="link4"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-2.6" upper="2.6" effort="100" velocity="2.0"/></joint>
  <joint name="j5" type="revolute"><parent link="link4"/><child link="link5"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-2.6" upper="2.6" effort="100" velocity="2.0"/></joint>
  <joint name="j6" type="revolute"><parent link="link5"/><child link="link6"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-2.6" upper="2.6" effort="100" velocity="2.0"/></joint>
  <joint name="j7" type="revolute"><parent link="link6"/><child link="link7"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-2.6" upper="2.6" effort="100" velocity="2.0"/></joint>
  <joint name="j8" type="revolute"><parent link="link7"/><child link="link8"/><origin xyz="0 0 0.06"/><axis xyz="0 0 1"/><limit lower="-3.1416" upper="3.1416" effort="100" velocity="2.0"/></joint>
  <link name="foot_a"/>
  <link name="foot_b"/>
  <joint name="foot_a_joint" type="fixed"><parent link="link0"/><child link="foot_a"/><origin xyz="0 0 0"/></joint>
  <joint name="foot_b_joint" type="fixed"><parent link="link8"/><child link="foot_b"/><origin xyz="0 0 0.08" rpy="3.14159265358979 0 0"/></joint>
</robot>
