# Pick-and-Place (thesis, background chapter): one Panda Q moves block B from the table onto the
# red table. This file is the commented reference example of the problem format; the complete
# schema is the docstring of ftamp.scene.loader.
#
# Units: metres and radians; keys ending in _deg take degrees. Unknown keys are errors.
# Names: [A-Za-z][A-Za-z0-9_]*, unique (case-insensitively), not ending in _init, not free/full.

format: ftamp-problem/1          # optional; the only version so far
name: pick_place
description: >-
  One Panda (Q), one block (B) on the table; goal: B on the red table.

# Robots (at least one). kind: panda (fixed base) | mobile_panda (planar x-y-yaw base, may take
# base_limits: [[xmin, xmax], [ymin, ymax]]) | urdf (needs urdf: <path relative to this file>).
robots:
  - name: Q
    kind: panda
    # World pose of the robot base. A pose is [x, y, z] or {xyz: [x, y, z]} plus at most one of
    # yaw / yaw_deg (about z), rpy / rpy_deg ([roll, pitch, yaw], R = Rz Ry Rx) or
    # quat ([w, x, y, z]). Like the Pandas of rai's pandasTable.g: on the table top (z = 0.6),
    # rotated 90 degrees about z so that the arm faces +y, across the table.
    base: {xyz: [0.0, -0.3, 0.6], yaw_deg: 90}
    # q_init: 7 arm joints; omitted = the Panda home [0, -0.5, 0, -2.0, 0, 1.6, 0.78].
    q_init: [0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.78]
    # gripper_frame: omitted = the robot model's end effector.

# Static boxes objects can be placed on. size: full side lengths [sx, sy, sz]; pose: world pose
# of the box CENTRE (so the top face of an upright box is at z + sz/2). placeable: default true.
# color (optional, for viewers): [r, g, b] or [r, g, b, a] in [0, 1].
surfaces:
  - name: table                  # the lab table: 2.3 x 1.24 m, top at z = 0.6
    size: [2.3, 1.24, 0.1]
    pose: {xyz: [0.0, 0.0, 0.55]}
    placeable: true
    color: [0.8, 0.8, 0.8]
  - name: red_table              # a red pad standing on the table, 0.54 m from Q's base
    size: [0.3, 0.3, 0.02]
    pose: {xyz: [0.3, 0.15, 0.61]}
    color: [1.0, 0.0, 0.0]

# Static boxes that are never supports (same keys as surfaces, without placeable).
obstacles: []

# Movable objects. kind: block (size [sx, sy, sz]) | ball (size: radius) | stick (size
# [length, radius] = capsule along the object's local x, or [sx, sy, sz] = thin box).
# init_parent: the surface or block the object rests on initially.
# init_pose: the pose of the object's centre RELATIVE TO THE CENTRE OF THE PARENT'S TOP FACE
# (axes of the parent). Short form {at: [x, y], yaw: ...}: resting upright, the height is derived
# (half the block height, the ball radius, ...). Full form: {xyz: [x, y, z], rpy: [...]} etc.
# Omitted: {at: [0, 0]}. Initial objects must not intersect each other, surfaces or obstacles
# (touching, within 1 mm, is fine) and must stand over their parent's top face.
objects:
  - name: B
    kind: block
    size: [0.06, 0.15, 0.09]     # the lab block
    init_parent: table
    init_pose: {at: [-0.3, 0.1], yaw_deg: 0}   # world centre (-0.3, 0.1, 0.645), 0.5 m from Q
    color: [0.2, 0.4, 1.0]

# Discrete goal: a partial assignment of the SAS+ variables. parents: {X: value of parent_X}
# with value a placeable surface, a robot (held), another block (stacked), X_init (back at /
# still at its initial placement) or, for a ball, a stick. robots: {R: free | full}.
goal:
  parents: {B: red_table}
  robots: {Q: free}

# Allowed actions: a list [pick, place, ...] or a mapping name -> restrictions ({} = none).
# Names: pick, place, handover, push, move. Restrictions (all optional, lists of names):
#   robots (all actions), objects, pairs {robot: [objects]} (pick/place/handover/push),
#   top_only: true (pick: only objects with nothing on them), targets and capacity {S: n}
#   (place), tools (push: the sticks). Omitted key: the default [pick, place].
actions:
  pick: {robots: [Q]}
  place: {targets: [table, red_table]}

# Settings (all optional): collision_margin [m] (default 0.01), waypoints_per_phase (20),
# grasps: {object: [top | two_finger | touch, ...]} (default by kind: block [top, two_finger],
# stick [two_finger], ball [touch]), placement: stable | centre (default stable: the centre of
# mass of every stack over its support; the thesis' benchmarks declare centre, each object's
# centre over its direct support, so that their figures stay comparable).
settings:
  placement: centre
  collision_margin: 0.01
  waypoints_per_phase: 20
  grasps: {B: [top, two_finger]}
