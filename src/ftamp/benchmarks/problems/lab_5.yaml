# Lab_5 (thesis ch. 5, Table 'NLP evaluations and CPU time': N0 = 12, N = 17): a six-block tower on the left pad, five blocks start on the right.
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
#   goal_left  (-1.1, -0.3):  0.70 m from Q, 1.50 m from W (at the table's left end)
#   goal_right (0.9, -0.15):  1.31 m from Q, 0.52 m from W
#
# Blocks: block4 (-0.8, 0.1) left (Q only); block1 (0.8, 0.1), block2 (0.8, 0.3),
# block3 (0.65, 0.4), block5 (0.55, 0.2), block6 (0.75, -0.1) right (W only; from Q: 1.27, 1.34,
# 1.26, 1.07, 1.17 m).
#
# Goal: the tower block4 / block1 / block2 / block3 / block5 / block6 (bottom to top) on goal_left.
# N0 = 12 (six pick/place pairs; discretely W may place on the left pad). Only Q reaches goal_left,
# so each of the five right blocks must pass from W to Q, at best with a handover (+1 each).
# The placement model (centre over support, below) lets the tower lean 0.075 m per level, in any
# direction: its top may stand 0.375 m nearer W than the pad, and W reached a block 0.98 m away
# at that height (0.515 m above its base). Rebuilt to the thesis' N: with the pad at
# (-0.9, -0.15) (lab_5_reach, 1.31 m from W) W stacks block5 and block6 itself (15 actions), at
# (-1.0, -0.3) block6 (16); at (-1.1, -0.3) the top stays >= 1.12 m from W. N = 12 + 5 = 17:
# <pick block4 Q, place block4 Q goal_left> then for b in block1, block2, block3, block5, block6:
# <pick b W, handover b W Q, place b Q (previous block)>.
# Schema: see pick_place.yaml and the docstring of ftamp.scene.loader.
format: ftamp-problem/1
name: lab_5
description: >-
  Two Pandas; a tower of all six blocks on the left pad; five blocks start out of the left arm's
  reach and need a handover each.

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
    pose: {xyz: [-1.1, -0.3, 0.61]}
    color: [0.1, 0.1, 0.9]
  - name: goal_right
    size: [0.08, 0.08, 0.02]
    pose: {xyz: [0.9, -0.15, 0.61]}
    color: [0.9, 0.1, 0.1]

objects:
  - name: block4
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: table
    init_pose: {at: [-0.8, 0.1], yaw_deg: 90}
    color: [0.6, 0.8, 0.6]
  - name: block1
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: table
    init_pose: {at: [0.8, 0.1], yaw_deg: 90}
    color: [0.6, 0.6, 0.8]
  - name: block2
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: table
    init_pose: {at: [0.8, 0.3], yaw_deg: 90}
    color: [0.8, 0.6, 0.8]
  - name: block3
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: table
    init_pose: {at: [0.65, 0.4], yaw_deg: 90}
    color: [0.8, 0.6, 0.6]
  - name: block5
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: table
    init_pose: {at: [0.55, 0.2], yaw_deg: 90}
    color: [0.6, 0.8, 0.8]
  - name: block6
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: table
    init_pose: {at: [0.75, -0.1], yaw_deg: 90}
    color: [0.8, 0.8, 0.8]

goal:
  parents: {block4: goal_left, block1: block4, block2: block1, block3: block2,
            block5: block3, block6: block5}
  robots: {Q: free, W: free}

actions:
  pick: {}
  place: {}
  handover: {}

# The thesis' placement model (each object's centre over its direct support), declared so
# that the figures stay comparable; a new problem file defaults to placement: stable.
settings:
  placement: centre
