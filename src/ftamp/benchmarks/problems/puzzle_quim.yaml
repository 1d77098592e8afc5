# Puzzle "quim" (rai lgp_benchmarks puzzles/quim.g, .lgp): two boxes must both go onto a
# 0.3 x 0.6 m goal strip behind a wall, on a bounded 2 x 2 m table.
# Follows the scene: the table (top at z = 0.55), the disc (radius 0.1 m, height 0.1 m, limits
# +-1 m) at (0.5, -0.5), obj1 0.3 x 0.3 x 0.1 m at (0.6, 0.5), obj2 at (0, -0.5), the obstacles
# _obs_top 0.1 x 0.5 m at (-0.5, -0.75), _obs_side 0.1 x 0.9 m at (-0.5, 0.55) and the bounds
# _top/_bottom/_left/_right (0.1 m high), the goal 0.3 x 0.6 m at (-0.75, 0.55); terminal
# (on goal obj1) (on goal obj2).
# Choices: the obstacles' names without the leading underscore (top_bound .. right_bound for
# _top .. _right); the disc's centre at z = 0.62 (2 cm above the table); see below. The two boxes fill the goal strip
# exactly, so with the 1 cm margin between them each overhangs it (placement: centre allows it).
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
name: puzzle_quim
description: A disc carries two boxes onto a goal strip behind a wall (rai puzzle quim).
robots:
- name: ego
  kind: urdf
  urdf: models/puzzle_disc_xy_quim.urdf
  base:
    xyz: [0.0, 0.0, 0.62]
  q_init: [0.5, -0.5]
  gripper_frame: ego
surfaces:
- name: table
  size: [2.0, 2.0, 0.1]
  pose:
    xyz: [0.0, 0.0, 0.5]
  color: [0.8, 0.8, 0.8]
- name: goal
  size: [0.3, 0.6, 0.01]
  pose:
    xyz: [-0.75, 0.55, 0.545]
  color: [0.4, 1.0, 0.4]
obstacles:
- name: obs_top
  size: [0.1, 0.5, 0.1]
  pose:
    xyz: [-0.5, -0.75, 0.6]
  color: &id001 [0.45, 0.45, 0.45]
- name: obs_side
  size: [0.1, 0.9, 0.1]
  pose:
    xyz: [-0.5, 0.55, 0.6]
  color: *id001
- name: top_bound
  size: [2.0, 0.05, 0.1]
  pose:
    xyz: [0.0, -1.0, 0.6]
  color: *id001
- name: bottom_bound
  size: [2.0, 0.05, 0.1]
  pose:
    xyz: [0.0, 1.0, 0.6]
  color: *id001
- name: left_bound
  size: [0.05, 2.0, 0.1]
  pose:
    xyz: [-1.0, 0.0, 0.6]
  color: *id001
- name: right_bound
  size: [0.05, 2.0, 0.1]
  pose:
    xyz: [1.0, 0.0, 0.6]
  color: *id001
objects:
- name: obj1
  kind: block
  size: [0.3, 0.3, 0.1]
  init_parent: table
  init_pose:
    at: [0.6, 0.5]
  color: [0.6, 0.1, 0.9]
- name: obj2
  kind: block
  size: [0.3, 0.3, 0.1]
  init_parent: table
  init_pose:
    at: [0.0, -0.5]
  color: [0.9, 0.1, 0.1]
goal:
  parents: {obj1: goal, obj2: goal}
actions:
  pick: {}
  place:
    targets: [table, goal]
settings:
  placement: centre
  collision_margin: 0.01
  waypoints_per_phase: 20
  grasps:
    obj1: [touch]
    obj2: [touch]
