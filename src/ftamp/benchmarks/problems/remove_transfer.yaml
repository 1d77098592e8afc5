# Obstacles-Tower with transfer (thesis ch. 5, real world): remove obstructing blocks, transfer blocks from the left to the right side; 16 actions (27.2 s in the thesis).
#
# Scene (shared by the Lab problems): rai's pandasTable.g lab — Pandas Q (left) and W (right) at
# (-0.4, -0.3) and (0.4, -0.3) on the 2.3 x 1.24 m table (top at z = 0.6), turned 90 deg about z
# (arms face +y). Lab blocks 0.06 x 0.15 x 0.09 m, turned 90 deg as in the thesis author's
# lab_setting_bench.g (long side along x). Goal pads ("spots") 0.08 x 0.08 m: a block's centre must
# lie over the pad, and two blocks (each containing a disc of radius 0.03, 0.01 m margin) cannot
# both stand on it, so a block on a pad makes it geometrically occupied; the discrete model
# (surfaces have no clear_ variable) does not know that.
# Reach (Panda TCP, top-down, checked with damped least-squares IK): about 0.8 m horizontally at
# table height, ~0.65 m at 0.5 m above the base; position-only about 0.93 m. "Reachable" below
# means <= 0.75 m from the base, "out of reach" >= 1.05 m.
#   goal_mid   (0, 0.05):     0.53 m from Q and from W
#   goal_left  (-0.9, -0.15): 0.52 m from Q, 1.31 m from W
#   goal_right (0.9, -0.15):  1.31 m from Q, 0.52 m from W
#
# blue (-0.8, 0.1), gray (-0.8, 0.3), red (-0.65, 0.4), green (-0.55, 0.2) start on the left, out
# of W's reach (1.27, 1.35, 1.26, 1.07 m); yellow stands on goal_right and brown on yellow.
# Goal: the tower blue / gray / red / green (bottom to top) on goal_right (only W reaches it:
# 0.52 m; 1.31 m from Q), grippers free at the end.
# N0 = 8 (discretely Q could place on goal_right, and goal_right could hold blue beside yellow).
# Geometrically: brown, then yellow, must leave goal_right (W: 2 + 2), and each of the four tower
# blocks must pass from Q to W, at best by a handover (pick Q, handover Q W, place W: 3 each).
# N = 4 + 4 * 3 = 16.
# Schema: see pick_place.yaml and the docstring of ftamp.scene.loader.
format: ftamp-problem/1
name: remove_transfer
description: >-
  Two Pandas; clear the right pad of brown and yellow, then move four blocks from the left side
  into a tower on the right pad, each by a handover.

robots:
  - name: Q
    kind: panda
    base: {xyz: [-0.4, -0.3, 0.6], yaw_deg: 90}
  - name: W
    kind: panda
    base: {xyz: [0.4, -0.3, 0.6], yaw_deg: 90}

surfaces:
  - name: table
    size: [2.3, 1.24, 0.1]
    pose: {xyz: [0.0, 0.0, 0.55]}
    color: [0.8, 0.8, 0.8]
  - name: goal_mid
    size: [0.08, 0.08, 0.02]
    pose: {xyz: [0.0, 0.05, 0.61]}
    color: [0.1, 0.9, 0.1]
  - name: goal_left
    size: [0.08, 0.08, 0.02]
    pose: {xyz: [-0.9, -0.15, 0.61]}
    color: [0.1, 0.1, 0.9]
  - name: goal_right
    size: [0.08, 0.08, 0.02]
    pose: {xyz: [0.9, -0.15, 0.61]}
    color: [0.9, 0.1, 0.1]

objects:
  - name: blue
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: table
    init_pose: {at: [-0.8, 0.1], yaw_deg: 90}
    color: [0.1, 0.2, 0.9]
  - name: gray
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: table
    init_pose: {at: [-0.8, 0.3], yaw_deg: 90}
    color: [0.5, 0.5, 0.5]
  - name: red
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: table
    init_pose: {at: [-0.65, 0.4], yaw_deg: 90}
    color: [0.9, 0.1, 0.1]
  - name: green
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: table
    init_pose: {at: [-0.55, 0.2], yaw_deg: 90}
    color: [0.1, 0.8, 0.2]
  - name: yellow
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: goal_right
    init_pose: {at: [0.0, 0.0], yaw_deg: 90}
    color: [0.95, 0.85, 0.1]
  - name: brown
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: yellow
    init_pose: {at: [0.0, 0.0], yaw_deg: 90}
    color: [0.55, 0.35, 0.15]

goal:
  parents: {blue: goal_right, gray: blue, red: gray, green: red}
  robots: {Q: free, W: free}

actions:
  pick: {}
  place: {}
  handover: {}

# The thesis' placement model (each object's centre over its direct support), declared so
# that the figures stay comparable; a new problem file defaults to placement: stable.
settings:
  placement: centre
