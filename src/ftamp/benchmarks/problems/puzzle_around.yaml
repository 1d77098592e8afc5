# Puzzle "around" (rai lgp_benchmarks puzzles/around.g, .lgp, .skt): four fixed blocks fill most of
# a small walled floor; a disc must carry the object around them to the goal, which lies
# behind block1 as seen from the object.
# Follows the scene: the walled 2.4 x 2.4 m floor (top at z = 0.1), the fixed blocks block1
# 0.6 x 0.6 m at (0.7, 0.7), block2 0.6 x 1.0 m at (0.7, -0.5), block3 0.2 x 0.2 m at (-0.1, -0.1),
# block4 1.0 x 0.6 m at (-0.5, 0.7) (0.2 m high; obstacles), the disc (radius 0.2 m, height 0.2 m,
# limits +-0.8 m) at (0.2, 0.2), the object at (0.7, 0.2), the goal 0.4 x 0.4 m at (0.2, 0.7);
# terminal (on goal obj).
# Choices: the object, a cylinder of radius 0.2 m in the scene, is a 0.28 x 0.28 x 0.2 m block
# (the square inscribed in its disc: ftamp's objects are blocks, balls and sticks); the disc's
# centre at z = 0.22; see below.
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
name: puzzle_around
description: A disc carries an object around four fixed blocks to the goal (rai puzzle around).
robots:
- name: ego
  kind: urdf
  urdf: models/puzzle_disc_xy_around.urdf
  base:
    xyz: [0.0, 0.0, 0.22]
  q_init: [0.2, 0.2]
  gripper_frame: ego
surfaces:
- name: floor
  size: [2.4, 2.4, 0.1]
  pose:
    xyz: [0.0, 0.0, 0.05]
  color: [0.7, 0.7, 0.7]
- name: goal
  size: [0.4, 0.4, 0.01]
  pose:
    xyz: [0.2, 0.7, 0.095]
  color: [0.5, 1.0, 0.0]
obstacles:
- name: wall_right
  size: [2.4, 0.2, 0.3]
  pose:
    xyz: [0.0, -1.1, 0.25]
  color: &id001 [0.45, 0.45, 0.45]
- name: wall_back
  size: [0.2, 2.4, 0.3]
  pose:
    xyz: [1.1, 0.0, 0.25]
  color: *id001
- name: wall_left
  size: [2.4, 0.2, 0.3]
  pose:
    xyz: [0.0, 1.1, 0.25]
  color: *id001
- name: wall_front
  size: [0.2, 2.4, 0.3]
  pose:
    xyz: [-1.1, 0.0, 0.25]
  color: *id001
- name: block1
  size: [0.6, 0.6, 0.2]
  pose:
    xyz: [0.7, 0.7, 0.2]
  color: *id001
- name: block2
  size: [0.6, 1.0, 0.2]
  pose:
    xyz: [0.7, -0.5, 0.2]
  color: *id001
- name: block3
  size: [0.2, 0.2, 0.2]
  pose:
    xyz: [-0.1, -0.1, 0.2]
  color: *id001
- name: block4
  size: [1.0, 0.6, 0.2]
  pose:
    xyz: [-0.5, 0.7, 0.2]
  color: *id001
objects:
- name: obj
  kind: block
  size: [0.28, 0.28, 0.2]
  init_parent: floor
  init_pose:
    at: [0.7, 0.2]
  color: [1.0, 0.5, 0.0]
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
