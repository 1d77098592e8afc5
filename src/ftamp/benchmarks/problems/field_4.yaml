# Field_4 (thesis ch. 5, Table 'NLP evaluations and CPU time': N0 = 6, N = 10): a tower at the fixed arm, two blocks brought by the mobile arm.
#
# Scene (shared by the Field problems; the thesis' Field: a fixed 7-DOF arm and a mobile 7-DOF arm
# on the floor). F: a fixed Panda on a workbench (1.2 x 1.0 m, top at z = 0.4), base (0, -0.35, 0.4)
# facing +y. M: rai's panda_mobile.g, a Panda on a planar x-y-yaw base on the floor (ftamp's
# mobile_panda: the arm's link0 at floor height, z = 0); M starts at (2.5, 1.2) facing +y and its
# base stays in base_limits x in [-3.2, 3.2], y in [0.75, 3.0] (in front of the bench).
# Tables (top at z = 0.4): the bench; the cart (0.6 x 0.4) at (0, 1.2), between bench and cart
# M can stand at y ~ 0.78 and reach both the cart and a handover point above the bench's front
# edge that F also reaches; west table at (-2.5, 1.8) and east table at (2.5, 1.8), 0.6 x 0.6.
# Pads (0.08 x 0.08, one block each): dock (-0.4, -0.45) at the bench's back edge (0.41 m from F;
# >= 1.2 m from any allowed M base, and a tower on it, leaning 0.075 m per level over its centre-
# over-support placement, keeps its top >= 1.05 m away: only F places there), west_pad
# (-2.5, 1.65), east_pad (2.5, 1.65). Rebuilt to the thesis' N: the earlier dock at (-0.4, -0.3),
# field_4_reach, lies 1.05 m from M's nearest base pose, and M stacks on the tower there itself.
# Reach (see lab_1.yaml): ~0.8 m top-down at the height of the arm base, less higher up.
# From M's start only the east table is reachable (east_pad 0.45 m); the cart, bench and west
# table are >= 2.5 m away. F reaches the bench only (cart >= 1.55 m, side tables >= 2.9 m).
#
# Plan lengths N count the thesis' base operators start-move / end-move: 2 actions per base
# relocation. The `move` action is declared below; today's discrete model (ftamp.pntc.domain)
# has no move operator yet, so the measured N0 is over pick / place / handover only.
#
# Objects: B1 on the bench (0.4, -0.3); B2, B3 on the cart at (-0.15, 1.2), (0.15, 1.2);
# B4 on the east table (2.6, 1.95) (not in the goal).
# Goal: the tower B1 / B2 / B3 (bottom to top) on dock. N0 = 6. Only F reaches dock (M: >= 1.2 m
# from any allowed base pose) and F does not reach the cart (>= 1.55 m), so B2 and B3 go from M to
# F by handover (3 actions each, better than a place + re-pick); M's start is 2.5 m from the cart:
# one relocation (2) to the gap between bench and cart, from where M reaches the cart and the
# handover point. B1: <pick B1 F, place B1 F dock>. N = 2 + 2 + 3 + 3 = 10:
# <start-move M, end-move M, pick B1 F, place B1 F dock, pick B2 M, handover B2 M F,
#  place B2 F B1, pick B3 M, handover B3 M F, place B3 F B2>.
# Schema: see pick_place.yaml and the docstring of ftamp.scene.loader.
format: ftamp-problem/1
name: field_4
description: >-
  A fixed Panda F and a mobile Panda M; a three-block tower on F's dock; two blocks are on a
  cart only M reaches after driving, and come to F by handover.

robots:
  - name: F
    kind: panda
    base: {xyz: [0.0, -0.35, 0.4], yaw_deg: 90}
  - name: M
    kind: mobile_panda
    base: {xyz: [2.5, 1.2, 0.0], yaw_deg: 90}     # start of the planar base: x, y, yaw
    q_init: [0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.78]
    base_limits: [[-3.2, 3.2], [0.75, 3.0]]

surfaces:
  - name: bench
    size: [1.2, 1.0, 0.4]
    pose: {xyz: [0.0, 0.0, 0.2]}
    color: [0.7, 0.6, 0.5]
  - name: cart
    size: [0.6, 0.4, 0.4]
    pose: {xyz: [0.0, 1.2, 0.2]}
    color: [0.6, 0.6, 0.7]
  - name: west_table
    size: [0.6, 0.6, 0.4]
    pose: {xyz: [-2.5, 1.8, 0.2]}
    color: [0.7, 0.7, 0.6]
  - name: east_table
    size: [0.6, 0.6, 0.4]
    pose: {xyz: [2.5, 1.8, 0.2]}
    color: [0.7, 0.7, 0.6]
  - name: dock
    size: [0.08, 0.08, 0.02]
    pose: {xyz: [-0.4, -0.45, 0.41]}
    color: [0.1, 0.9, 0.1]
  - name: west_pad
    size: [0.08, 0.08, 0.02]
    pose: {xyz: [-2.5, 1.65, 0.41]}
    color: [0.1, 0.1, 0.9]
  - name: east_pad
    size: [0.08, 0.08, 0.02]
    pose: {xyz: [2.5, 1.65, 0.41]}
    color: [0.9, 0.1, 0.1]

objects:
  - name: B1
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: bench
    init_pose: {at: [0.4, -0.3], yaw_deg: 90}
    color: [0.1, 0.2, 0.9]
  - name: B2
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: cart
    init_pose: {at: [-0.15, 0.0], yaw_deg: 90}
    color: [0.9, 0.1, 0.1]
  - name: B3
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: cart
    init_pose: {at: [0.15, 0.0], yaw_deg: 90}
    color: [0.1, 0.8, 0.2]
  - name: B4
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: east_table
    init_pose: {at: [0.1, 0.15], yaw_deg: 90}
    color: [0.95, 0.85, 0.1]

goal:
  parents: {B1: dock, B2: B1, B3: B2}
  robots: {F: free, M: free}

actions:
  pick: {}
  place: {}
  handover: {}
  move: {robots: [M]}      # start-move / end-move of the thesis; see the header

# The thesis' placement model (each object's centre over its direct support), declared so
# that the figures stay comparable; a new problem file defaults to placement: stable.
settings:
  placement: centre
