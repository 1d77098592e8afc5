# Puzzle "2blocks" (rai lgp_benchmarks puzzles/2blocks.g, .lgp, .skt): the 1 x 1 m goal in a corner
# is closed off by two movable bars; a disc must move a bar out of the way, then bring the 0.3 m
# box from the opposite side of the floor into the goal.
# Follows the scene: the walled 4.2 x 4.2 m floor (_base-walls.g, top at z = 0.1), the disc
# (radius 0.2 m, height 0.2 m, limits +-1.8 m) at (0, 0), block1 0.8 x 0.2 x 0.2 m at (-1.5, 1.0),
# block2 0.2 x 1.0 x 0.2 m at (-0.9, 1.4) (both movable), obj 0.3 m at (1.5, -0.5), the goal
# 1.0 x 1.0 m at (-1.5, 1.5); terminal (on goal obj).
# Choices: the disc's centre at z = 0.22 (the scene: resting on the floor); the bars 2 cm shorter
# (0.78 and 0.98 m: in the scene they touch the walls, ftamp keeps 1 cm between an object and an
# obstacle) and the goal 0.76 x 0.76 m (in the scene the bars lie on its edge; ftamp keeps an
# object 1 cm from a surface it does not rest on); the bars may be put anywhere on the floor
# (the scene's skeleton puts one on the floor); see below.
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
name: puzzle_2blocks
description: A disc moves a bar that closes off the goal corner, then carries a box into it (rai puzzle
  2blocks).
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
  size: [0.76, 0.76, 0.01]
  pose:
    xyz: [-1.5, 1.5, 0.095]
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
objects:
- name: block1
  kind: block
  size: [0.78, 0.2, 0.2]
  init_parent: floor
  init_pose:
    at: [-1.5, 1.0]
  color: [0.9, 0.9, 0.9]
- name: block2
  kind: block
  size: [0.2, 0.98, 0.2]
  init_parent: floor
  init_pose:
    at: [-0.9, 1.4]
  color: [0.9, 0.9, 0.9]
- name: obj
  kind: block
  size: [0.3, 0.3, 0.3]
  init_parent: floor
  init_pose:
    at: [1.5, -0.5]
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
    block1: [touch]
    block2: [touch]
    obj: [touch]
