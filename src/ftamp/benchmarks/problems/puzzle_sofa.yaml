# Puzzle "sofa" (rai lgp_benchmarks puzzles/sofa.g, .lgp): the moving-sofa problem: a disc that
# can turn must carry a 0.3 x 0.6 m box through a corridor with a corner to the goal.
# Follows the scene: the 3 x 3 m table (top at z = 0.55), the disc on transXYPhi (radius 0.15 m,
# height 0.1 m; limits +-1.5 m, +-4 rad) at (-0.3, -0.3), the box 0.3 x 0.6 x 0.1 m at
# (0.75, 0.75), the obstacles _obs_wall_middle 1.65 x 0.05 m at (0.675, -0.2), _obs_wall_middle_2
# 0.05 x 0.5 m at (-0.125, 0.05), _obs_wall_middle3 0.8 x 0.8 m at (-0.5, 0.5) and the four bounds
# (0.1 m high), the goal 0.2 x 0.2 m at (-0.75, -0.75); terminal (poseEq goal obj).
# Choices: the disc is models/puzzle_disc_xyphi.urdf (a revolute joint about z after x, y); the
# obstacles' names without the leading underscore; the disc's centre at z = 0.62 (2 cm above the table); poseEq as
# placement on the goal pad; see below.
# Common to the puzzle files (the rai group's "effort level search" puzzles, 120 s limit there):
# * the rai scene's agent (a disc on a transXY joint that grasps by touch, pnp-byTouch.fol) is a
#   URDF robot (models/puzzle_disc_*.urdf): prismatic x, y (here also a revolute phi), a cylinder link 'ego' whose centre is
#   the gripper frame; its height above the floor is chosen (2 cm of clearance) where the scene
#   lets it rest on the floor, since ftamp keeps a collision margin (1 cm) to the floor;
# * rai's touch (the disc and the object at distance 0, the relative pose then fixed) is ftamp's
#   touch grasp: the disc's centre on the object's surface, the disc's body exempt against the
#   object it holds, so a held object overlaps the disc by the disc's radius (a smaller carried
#   footprint than the scene's);
# * a goal region (rai: a shape with contact 0 and is_place, or is_pose with poseEq) is a 1 cm pad
#   whose top is level with the floor, with placement: centre (the object's centre over the pad;
#   poseEq is looser here: within the pad, not at its pose);
# * the scene's coll list is ftamp's default: every robot/object/obstacle pair is checked;
# * actions pick and place (place on the floor and on the goal pad).
format: ftamp-problem/1
name: puzzle_sofa
description: A turning disc carries a long box round a corner to the goal (rai puzzle sofa).
robots:
- name: ego
  kind: urdf
  urdf: models/puzzle_disc_xyphi.urdf
  base:
    xyz: [0.0, 0.0, 0.62]
  q_init: [-0.3, -0.3, 0.0]
  gripper_frame: ego
surfaces:
- name: table
  size: [3.0, 3.0, 0.1]
  pose:
    xyz: [0.0, 0.0, 0.5]
  color: [0.8, 0.8, 0.8]
- name: goal
  size: [0.2, 0.2, 0.01]
  pose:
    xyz: [-0.75, -0.75, 0.545]
  color: [0.4, 1.0, 0.4]
obstacles:
- name: obs_wall_middle
  size: [1.65, 0.05, 0.1]
  pose:
    xyz: [0.675, -0.2, 0.6]
  color: &id001 [0.45, 0.45, 0.45]
- name: obs_wall_middle_2
  size: [0.05, 0.5, 0.1]
  pose:
    xyz: [-0.125, 0.05, 0.6]
  color: *id001
- name: obs_wall_middle3
  size: [0.8, 0.8, 0.1]
  pose:
    xyz: [-0.5, 0.5, 0.6]
  color: *id001
- name: obs_right_bound
  size: [0.05, 3.0, 0.1]
  pose:
    xyz: [-1.475, 0.0, 0.6]
  color: *id001
- name: obs_left_bound
  size: [0.05, 3.0, 0.1]
  pose:
    xyz: [1.475, 0.0, 0.6]
  color: *id001
- name: obs_bottom_bound
  size: [3.0, 0.05, 0.1]
  pose:
    xyz: [0.0, 1.475, 0.6]
  color: *id001
- name: obs_top_bound
  size: [3.0, 0.05, 0.1]
  pose:
    xyz: [0.0, -1.475, 0.6]
  color: *id001
objects:
- name: obj
  kind: block
  size: [0.3, 0.6, 0.1]
  init_parent: table
  init_pose:
    at: [0.75, 0.75]
  color: [0.9, 0.1, 0.1]
goal:
  parents: {obj: goal}
actions:
  pick: {}
  place:
    targets: [table, goal]
settings:
  placement: centre
  collision_margin: 0.01
  waypoints_per_phase: 20
  grasps:
    obj: [touch]
