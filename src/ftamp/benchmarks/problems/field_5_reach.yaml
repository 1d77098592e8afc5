# Field_5, reach variant: the layout before field_5.yaml was rebuilt to the thesis' plan length.
# Easier than the thesis' Field_5: the shortest feasible plan has 10 actions (thesis N = 11),
# because the dock lies 1.05 m in front of M's nearest base pose: M places B2 and B3 on the tower
# itself. Kept as a problem of its own; its figures are not comparable with the thesis' Field_5.
#
# Field_5 (thesis ch. 5, Table 'NLP evaluations and CPU time': N0 = 6, N = 11): a tower at the fixed arm, all three blocks brought by the mobile arm.
#
# Scene (shared by the Field problems; the thesis' Field: a fixed 7-DOF arm and a mobile 7-DOF arm
# on the floor). F: a fixed Panda on a workbench (1.2 x 1.0 m, top at z = 0.4), base (0, -0.35, 0.4)
# facing +y. M: rai's panda_mobile.g, a Panda on a planar x-y-yaw base on the floor (ftamp's
# mobile_panda: the arm's link0 at floor height, z = 0); M starts at (2.5, 1.2) facing +y and its
# base stays in base_limits x in [-3.2, 3.2], y in [0.75, 3.0] (in front of the bench).
# Tables (top at z = 0.4): the bench; the cart (0.6 x 0.4) at (0, 1.2), between bench and cart
# M can stand at y ~ 0.78 and reach both the cart and a handover point above the bench's front
# edge that F also reaches; west table at (-2.5, 1.8) and east table at (2.5, 1.8), 0.6 x 0.6.
# Pads (0.08 x 0.08, one block each): dock (-0.4, -0.3) on the bench (0.40 m from F; from any
# allowed M base >= 1.1 m: only F places there), west_pad (-2.5, 1.65), east_pad (2.5, 1.65).
# Reach (see lab_1.yaml): ~0.8 m top-down at the height of the arm base, less higher up.
# From M's start only the east table is reachable (east_pad 0.45 m); the cart, bench and west
# table are >= 2.5 m away. F reaches the bench only (cart >= 1.55 m, side tables >= 2.9 m).
#
# Plan lengths N count the thesis' base operators start-move / end-move: 2 actions per base
# relocation. The `move` action is declared below; today's discrete model (ftamp.pntc.domain)
# has no move operator yet, so the measured N0 is over pick / place / handover only.
#
# Objects: B1, B2, B3 on the cart at (-0.15, 1.2), (0.15, 1.2), (0, 1.32) (B3 0.06 m behind
# the other two: grasps must avoid the neighbours); B4 on the bench
# (0.4, -0.3), not in the goal.
# Goal: the tower B1 / B2 / B3 (bottom to top) on dock. N0 = 6. As in Field_4, every tower block
# is on the cart: one relocation of M (2) and three handovers: N = 2 + 3 * 3 = 11:
# <start-move M, end-move M, then for b in B1, B2, B3: pick b M, handover b M F, place b F (dock,
#  B1, B2)>.
# Schema: see pick_place.yaml and the docstring of ftamp.scene.loader.
format: ftamp-problem/1
name: field_5_reach
description: >-
  A fixed Panda F and a mobile Panda M; a three-block tower on F's dock from blocks on a cart
  that only M reaches after driving: three handovers.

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
    pose: {xyz: [-0.4, -0.3, 0.41]}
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
    init_parent: cart
    init_pose: {at: [-0.15, 0.0], yaw_deg: 90}
    color: [0.1, 0.2, 0.9]
  - name: B2
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: cart
    init_pose: {at: [0.15, 0.0], yaw_deg: 90}
    color: [0.9, 0.1, 0.1]
  - name: B3
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: cart
    init_pose: {at: [0.0, 0.12], yaw_deg: 90}
    color: [0.1, 0.8, 0.2]
  - name: B4
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: bench
    init_pose: {at: [0.4, -0.3], yaw_deg: 90}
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
