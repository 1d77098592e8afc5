# Obstacles-Tower (thesis ch. 5, real-world figure): remove 2 obstructing blocks, stack 4; 12 actions (8.8 s in the thesis).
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
# As in the thesis' figure: build the tower blue / gray / red / green (bottom to top) on the central
# spot (goal_mid) after moving the brown and yellow blocks away. Here yellow stands on goal_mid and
# brown on yellow. blue (0.8, 0.1) and red (0.8, 0.3) are on the right (W), gray (-0.8, 0.1) and
# green (-0.8, 0.3) on the left (Q); goal_mid is reachable by both.
# N0 = 8: the discrete model lets blue share goal_mid with yellow. Geometrically goal_mid holds one
# block, so yellow must leave it, and yellow can only be picked once brown is off it: pick + place
# brown (2), pick + place yellow (2), then the four tower blocks, each picked by its side's arm and
# placed directly (8). N = 12. Both grippers must be free at the end (no obstacle kept in a hand).
# Schema: see pick_place.yaml and the docstring of ftamp.scene.loader.
format: ftamp-problem/1
name: remove2_stack4
description: >-
  Two Pandas; move brown and yellow (stacked on the middle pad) away, then build blue-gray-red-
  green on the middle pad.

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
    init_pose: {at: [0.8, 0.1], yaw_deg: 90}
    color: [0.1, 0.2, 0.9]
  - name: gray
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: table
    init_pose: {at: [-0.8, 0.1], yaw_deg: 90}
    color: [0.5, 0.5, 0.5]
  - name: red
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: table
    init_pose: {at: [0.8, 0.3], yaw_deg: 90}
    color: [0.9, 0.1, 0.1]
  - name: green
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: table
    init_pose: {at: [-0.8, 0.3], yaw_deg: 90}
    color: [0.1, 0.8, 0.2]
  - name: yellow
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: goal_mid
    init_pose: {at: [0.0, 0.0], yaw_deg: 90}
    color: [0.95, 0.85, 0.1]
  - name: brown
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: yellow
    init_pose: {at: [0.0, 0.0], yaw_deg: 90}
    color: [0.55, 0.35, 0.15]

goal:
  parents: {blue: goal_mid, gray: blue, red: gray, green: red}
  robots: {Q: free, W: free}

actions:
  pick: {}
  place: {}
  handover: {}

# The thesis' placement model (each object's centre over its direct support), declared so
# that the figures stay comparable; a new problem file defaults to placement: stable.
settings:
  placement: centre
