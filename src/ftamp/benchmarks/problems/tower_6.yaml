# Tower (thesis ch. 5, 'Real-Time Planning in the Real World'): a 6-block tower in the centre of the table, 12 actions (2.8 s in the thesis).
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
# Blocks: the standard lab layout (see lab_1.yaml): block1..3 on the right (W only), block4..6 on
# the left (Q only). Goal: the tower block1 / block4 / block2 / block5 / block3 / block6 (bottom to
# top) on goal_mid, which both arms reach (0.53 m; top block centre 0.515 m above the bases).
# N0 = 12 and N = 12: every block is picked by the arm on its side and placed directly on the
# tower; no handover or obstacle removal is needed.
# Schema: see pick_place.yaml and the docstring of ftamp.scene.loader.
format: ftamp-problem/1
name: tower_6
description: >-
  Two Pandas build a six-block tower on the middle pad, each arm bringing the blocks of its
  side.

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
  - name: block4
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: table
    init_pose: {at: [-0.8, 0.1], yaw_deg: 90}
    color: [0.6, 0.8, 0.6]
  - name: block5
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: table
    init_pose: {at: [-0.8, 0.3], yaw_deg: 90}
    color: [0.6, 0.8, 0.8]
  - name: block6
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: table
    init_pose: {at: [-0.65, 0.4], yaw_deg: 90}
    color: [0.8, 0.8, 0.8]

goal:
  parents: {block1: goal_mid, block4: block1, block2: block4, block5: block2,
            block3: block5, block6: block3}
  robots: {Q: free, W: free}

actions:
  pick: {}
  place: {}
  handover: {}

# The thesis' placement model (each object's centre over its direct support), declared so
# that the figures stay comparable; a new problem file defaults to placement: stable.
settings:
  placement: centre
