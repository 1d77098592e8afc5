# Puzzle "around2" (rai lgp_benchmarks puzzles/around2.g, .lgp): on a bounded 2 x 2 m table, the
# box must go from the right half to the goal on the left, around a wall that closes the lower
# part and through the gap beside a block in the middle.
# Follows the scene: the table (top at z = 0.55), the disc (radius 0.15 m, height 0.1 m, limits
# +-1 m) at (-0.3, -0.3), the box 0.3 x 0.3 x 0.1 m at (0.75, 0.4), the obstacles _obs_top_right
# 0.5 x 1.2 m at (-0.75, -0.4), _obs_top_left 0.5 x 1.2 m at (0.75, -0.4), _obs_bottom_left
# 2 x 0.4 m at (0, 0.8), _obs_middle 0.35 m at (0, 0) and the four bounds (0.1 m high), the goal
# 0.2 x 0.2 m at (-0.75, 0.4); terminal (poseEq goal obj).
# Choices: the obstacles' names without the scene's leading underscore (ftamp names start with a
# letter); the disc's centre at z = 0.62 (2 cm above the table); poseEq as placement on the goal pad; see below.
# Common to the puzzle files (the rai group's "effort level search" puzzles, 120 s limit there):
# * the rai scene's agent (a disc on a transXY joint that grasps by touch, pnp-byTouch.fol) is a
#   URDF robot (models/puzzle_disc_*.urdf): prismatic x, y, a cylinder link 'ego' whose centre is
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
name: puzzle_around2
description: A disc carries a box around walls to a goal pose on the other side of a table (rai puzzle
  around2).
robots:
- name: ego
  kind: urdf
  urdf: models/puzzle_disc_xy_around2.urdf
  base:
    xyz: [0.0, 0.0, 0.62]
  q_init: [-0.3, -0.3]
  gripper_frame: ego
surfaces:
- name: table
  size: [2.0, 2.0, 0.1]
  pose:
    xyz: [0.0, 0.0, 0.5]
  color: [0.8, 0.8, 0.8]
- name: goal
  size: [0.2, 0.2, 0.01]
  pose:
    xyz: [-0.75, 0.4, 0.545]
  color: [0.4, 1.0, 0.4]
obstacles:
- name: obs_top_right
  size: [0.5, 1.2, 0.1]
  pose:
    xyz: [-0.75, -0.4, 0.6]
  color: &id001 [0.45, 0.45, 0.45]
- name: obs_top_left
  size: [0.5, 1.2, 0.1]
  pose:
    xyz: [0.75, -0.4, 0.6]
  color: *id001
- name: obs_bottom_left
  size: [2.0, 0.4, 0.1]
  pose:
    xyz: [0.0, 0.8, 0.6]
  color: *id001
- name: obs_middle
  size: [0.35, 0.35, 0.1]
  pose:
    xyz: [0.0, 0.0, 0.6]
  color: *id001
- name: obs_right_bound
  size: [0.05, 2.0, 0.1]
  pose:
    xyz: [-0.975, 0.0, 0.6]
  color: *id001
- name: obs_left_bound
  size: [0.05, 2.0, 0.1]
  pose:
    xyz: [0.975, 0.0, 0.6]
  color: *id001
- name: obs_bottom_bound
  size: [2.0, 0.05, 0.1]
  pose:
    xyz: [0.0, 0.975, 0.6]
  color: *id001
- name: obs_top_bound
  size: [2.0, 0.05, 0.1]
  pose:
    xyz: [0.0, -0.975, 0.6]
  color: *id001
objects:
- name: obj
  kind: block
  size: [0.3, 0.3, 0.1]
  init_parent: table
  init_pose:
    at: [0.75, 0.4]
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
