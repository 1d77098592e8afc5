# Puzzle "cross-box" (rai lgp_benchmarks puzzles/cross-box.g, .lgp, .skt): a disc must carry
# a 0.3 m box out of a maze of seven walls into the 0.2 m goal in the far corner.
# Follows the scene: the walled 4.2 x 4.2 m floor (_base-walls.g, top at z = 0.1), the disc
# (radius 0.2 m, height 0.2 m, limits +-1.8 m) at (0, 0), the box at (-0.5, 1.4), the walls
# wall1_v .. wall8_h at their poses and sizes (0.3 m high), the goal 0.2 x 0.2 m at (-1.7, 1.7);
# terminal (on goal obj). The scene's skeleton is pick, place on goal.
# Choices: the disc's centre at z = 0.22 (the scene: resting on the floor); see below.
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
name: puzzle_cross_box
description: A disc carries a box out of a maze of walls to the goal in the far corner (rai puzzle cross-box).
robots:
- name: ego
  kind: urdf
  urdf: models/puzzle_disc_xy.urdf
  base:
    xyz: [0.0, 0.0, 0.22]
  q_init: [0.0, 0.0]
  gripper_frame: ego
surfaces:
- name: floor
  size: [4.2, 4.2, 0.1]
  pose:
    xyz: [0.0, 0.0, 0.05]
  color: [0.7, 0.52, 0.45]
- name: goal
  size: [0.2, 0.2, 0.01]
  pose:
    xyz: [-1.7, 1.7, 0.095]
  color: [1.0, 0.3, 0.3]
obstacles:
- name: wall_right
  size: [4.2, 0.2, 0.3]
  pose:
    xyz: [0.0, -2.0, 0.25]
  color: &id001 [0.45, 0.45, 0.45]
- name: wall_back
  size: [0.2, 4.2, 0.3]
  pose:
    xyz: [2.0, 0.0, 0.25]
  color: *id001
- name: wall_left
  size: [4.2, 0.2, 0.3]
  pose:
    xyz: [0.0, 2.0, 0.25]
  color: *id001
- name: wall_front
  size: [0.2, 4.2, 0.3]
  pose:
    xyz: [-2.0, 0.0, 0.25]
  color: *id001
- name: wall1_v
  size: [0.1, 1.0, 0.3]
  pose:
    xyz: [-1.0, 1.5, 0.25]
  color: *id001
- name: wall2_h
  size: [1.0, 0.1, 0.3]
  pose:
    xyz: [-0.5, 1.0, 0.25]
  color: *id001
- name: wall3_v
  size: [0.1, 1.0, 0.3]
  pose:
    xyz: [-1.0, 0.05, 0.25]
  color: *id001
- name: wall4_h
  size: [1.0, 0.1, 0.3]
  pose:
    xyz: [-0.5, 0.5, 0.25]
  color: *id001
- name: wall5_v
  size: [0.1, 1.0, 0.3]
  pose:
    xyz: [-1.55, 0.05, 0.25]
  color: *id001
- name: wall6_h
  size: [0.4, 0.1, 0.3]
  pose:
    xyz: [-1.8, 0.5, 0.25]
  color: *id001
- name: wall8_h
  size: [0.5, 0.1, 0.3]
  pose:
    xyz: [-1.75, 1.0, 0.25]
  color: *id001
objects:
- name: obj
  kind: block
  size: [0.3, 0.3, 0.3]
  init_parent: floor
  init_pose:
    at: [-0.5, 1.4]
  color: [0.0, 0.0, 1.0]
goal:
  parents: {obj: goal}
actions:
  pick: {}
  place:
    targets: [floor, goal]
settings:
  placement: centre
  collision_margin: 0.01
  waypoints_per_phase: 20
  grasps:
    obj: [touch]
