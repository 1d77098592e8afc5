# Blocks-1, reach-split variant (ftamp's; harder than the thesis' Blocks-1, see blocks_1.yaml): a three-block tower whose base is covered.
#
# Thesis (ch. 4, "Benchmarks"): Blocks — two 7-DOF arms pick and place blocks to build a
# specified tower, like Blocksworld but with motion plans; up to 12 movable objects; "robots can
# hold a stack of blocks, move the boxes, and place several objects on top of other objects".
# Six problems Blocks-0..5 that grow in goal size and number of objects; the thesis gives no
# scene coordinates nor plan lengths (its table: time / pose / keyframe calls only).
# Robots may hold a stack (pick stacks: a block is picked with the blocks built on it, which
# move along, and put down on a surface). Deviations (our discrete model, ftamp.pntc.domain): a block that *starts* on
# another sits at its initial world pose until it is picked, so an initial stack is taken apart
# from the top; a block carries at most one block; nothing is taken off or put on a held block
# (the top of a carried stack may take one); there are no boxes.
# Only pick and place, as in the thesis (no handover).
#
# Scene (shared by blocks_split_0..5): rai's pandasTable.g lab — Pandas Q (left) and W (right) at
# (-0.4, -0.3) and (0.4, -0.3), turned 90 deg about z, on the 2.3 x 1.24 x 0.1 m table (top at
# z = 0.6); cubes 0.06 m; goal pads 0.08 x 0.08 m (a block's centre must be over the pad):
#   goal_mid (0, 0.05): 0.53 m from Q and W; goal_left (-0.9, -0.15): 0.52 m from Q, 1.31 m
#   from W; goal_right (0.9, -0.15): 1.31 m from Q, 0.52 m from W.
# Block spots: left L* blocks at x <= -0.6 (0.42..0.69 m from Q, >= 1.14 m from W: Q only),
# right R* blocks mirrored (W only). The Panda reaches ~0.75 m reliably, so a block goes from the
# left to the right half (or back) only through a relay placement on the middle of the table
# (reached by both, e.g. (0, 0.2): 0.64 m): +2 actions. The discrete model does not know reach,
# so optimal discrete plans (N0) use the wrong arm and are geometrically infeasible; N below is
# the shortest plan that respects reach (argued per block: a cross block needs >= 4 actions, a
# block that must be set aside >= 4, any other goal block >= 2; the bound is attained).
# N0: optimal, Fast Downward astar(lmcut()) — astar(hmax()) gives the same where it finishes.
#
# Built: 8 blocks (L1..L4 left, R1..R4 right), L2 stacked on L1; goal: L1 / R1 / L2 on goal_mid.
# N0 = 6 (astar-hmax and astar(lmcut())): Q holds L2 while W moves L1 and R1, then Q puts L2 on
# R1 — W cannot reach L1 (1.19 m). N = 8: Q must put L2 down (table, +2) before it can move L1:
# <Q: L2 -> table, L1 -> goal_mid>, <W: R1 -> L1>, <Q: L2 -> R1>.
# Schema: see pick_place.yaml and the docstring of ftamp.scene.loader.
format: ftamp-problem/1
name: blocks_split_1
description: >-
  Two Pandas, eight cubes; unstack L2 from L1 and build L1 / R1 / L2 on the middle pad.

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
    pose: {xyz: [0.00, 0.05, 0.61]}
    color: [0.1, 0.9, 0.1]
  - name: goal_left
    size: [0.08, 0.08, 0.02]
    pose: {xyz: [-0.90, -0.15, 0.61]}
    color: [0.1, 0.1, 0.9]
  - name: goal_right
    size: [0.08, 0.08, 0.02]
    pose: {xyz: [0.90, -0.15, 0.61]}
    color: [0.9, 0.1, 0.1]

objects:
  - name: L1
    kind: block
    size: [0.06, 0.06, 0.06]
    init_parent: table
    init_pose: {at: [-0.70, 0.15]}
    color: [0.85, 0.35, 0.25]
  - name: L2
    kind: block
    size: [0.06, 0.06, 0.06]
    init_parent: L1
    init_pose: {at: [0.0, 0.0]}
    color: [0.85, 0.35, 0.25]
  - name: L3
    kind: block
    size: [0.06, 0.06, 0.06]
    init_parent: table
    init_pose: {at: [-0.85, 0.05]}
    color: [0.85, 0.35, 0.25]
  - name: L4
    kind: block
    size: [0.06, 0.06, 0.06]
    init_parent: table
    init_pose: {at: [-0.70, 0.00]}
    color: [0.85, 0.35, 0.25]
  - name: R1
    kind: block
    size: [0.06, 0.06, 0.06]
    init_parent: table
    init_pose: {at: [0.70, 0.15]}
    color: [0.25, 0.45, 0.85]
  - name: R2
    kind: block
    size: [0.06, 0.06, 0.06]
    init_parent: table
    init_pose: {at: [0.85, 0.05]}
    color: [0.25, 0.45, 0.85]
  - name: R3
    kind: block
    size: [0.06, 0.06, 0.06]
    init_parent: table
    init_pose: {at: [0.70, 0.00]}
    color: [0.25, 0.45, 0.85]
  - name: R4
    kind: block
    size: [0.06, 0.06, 0.06]
    init_parent: table
    init_pose: {at: [0.60, 0.30]}
    color: [0.25, 0.45, 0.85]

goal:
  parents: {L1: goal_mid, R1: L1, L2: R1}
  robots: {Q: free, W: free}

actions:
  pick: {stacks: true}
  place: {}

# The thesis' placement model (each object's centre over its direct support), declared so
# that the figures stay comparable; a new problem file defaults to placement: stable.
settings:
  placement: centre
