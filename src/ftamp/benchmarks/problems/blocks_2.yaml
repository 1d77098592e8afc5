# Blocks-2 (thesis ch. 4; not solved by MBTS-0; N4-eager 60.4 s): shared workspace.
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
# Scene (shared by Blocks-0..5): rai's pandasTable.g lab — Pandas Q (left) and W (right) at
# (-0.4, -0.3) and (0.4, -0.3), turned 90 deg about z, on the 2.3 x 1.24 x 0.1 m table (top at
# z = 0.6); cubes 0.06 m; goal pads 0.08 x 0.08 m (a block's centre must be over the pad).
# A shared workspace: every block and pad lies between the arms, where both reach (measured
# with the keyframes NLP of a pick: both arms pick a cube anywhere in x in [-0.3, 0.3] for
# y <= 0.15, and in [-0.2, 0.2] at y = 0.3). Cubes at x = +-0.09, +-0.27 and y = -0.12, 0.02,
# 0.16 (L* left of the middle, R* mirrored), pads goal_left (-0.15, 0.3), goal_mid (0, 0.3),
# goal_right (0.15, 0.3). Why shared: the thesis' own counts say that its first or second
# tested plan is geometrically feasible (N=4 meta: 1.3-2.8 Keyframes-NLP calls per run on
# Blocks-0..4, 12.6-20.8 Pose-NLP calls); a layout where each arm reaches only its half makes
# every optimal discrete plan infeasible (that harder variant is blocks_split_k). Geometry still
# matters through the towers' height, held stacks and the two arms in one workspace.
# N0: optimal, Fast Downward astar(lmcut()) — astar(hmax()) gives the same where it finishes.
# N: the shortest geometrically feasible plan found (fnpp_trng, keyframes, seed 0).
#
# Built: 10 cubes (L1..L5, R1..R5), R2 stacked on R1; goal: L1 / R1 / L2 / R2 on goal_left
# (top block centre 0.21 m above the pad).
# N0 = 8; N = 8 (every arm reaches every block and pad, so an optimal discrete
# plan is feasible unless the arms or a tower get in the way).
# Schema: see pick_place.yaml and the docstring of ftamp.scene.loader.
format: ftamp-problem/1
name: blocks_2
description: >-
  Two Pandas, ten cubes between them; a four-block tower L1 / R1 / L2 / R2 on the left pad;
  R1 and R2 start stacked.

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
    pose: {xyz: [0.00, 0.30, 0.61]}
    color: [0.1, 0.9, 0.1]
  - name: goal_left
    size: [0.08, 0.08, 0.02]
    pose: {xyz: [-0.15, 0.30, 0.61]}
    color: [0.1, 0.1, 0.9]
  - name: goal_right
    size: [0.08, 0.08, 0.02]
    pose: {xyz: [0.15, 0.30, 0.61]}
    color: [0.9, 0.1, 0.1]

objects:
  - name: L1
    kind: block
    size: [0.06, 0.06, 0.06]
    init_parent: table
    init_pose: {at: [-0.09, 0.02]}
    color: [0.85, 0.35, 0.25]
  - name: L2
    kind: block
    size: [0.06, 0.06, 0.06]
    init_parent: table
    init_pose: {at: [-0.27, 0.02]}
    color: [0.85, 0.35, 0.25]
  - name: L3
    kind: block
    size: [0.06, 0.06, 0.06]
    init_parent: table
    init_pose: {at: [-0.09, -0.12]}
    color: [0.85, 0.35, 0.25]
  - name: L4
    kind: block
    size: [0.06, 0.06, 0.06]
    init_parent: table
    init_pose: {at: [-0.27, -0.12]}
    color: [0.85, 0.35, 0.25]
  - name: L5
    kind: block
    size: [0.06, 0.06, 0.06]
    init_parent: table
    init_pose: {at: [-0.09, 0.16]}
    color: [0.85, 0.35, 0.25]
  - name: R1
    kind: block
    size: [0.06, 0.06, 0.06]
    init_parent: table
    init_pose: {at: [0.09, 0.02]}
    color: [0.25, 0.45, 0.85]
  - name: R2
    kind: block
    size: [0.06, 0.06, 0.06]
    init_parent: R1
    init_pose: {at: [0.0, 0.0]}
    color: [0.25, 0.45, 0.85]
  - name: R3
    kind: block
    size: [0.06, 0.06, 0.06]
    init_parent: table
    init_pose: {at: [0.09, -0.12]}
    color: [0.25, 0.45, 0.85]
  - name: R4
    kind: block
    size: [0.06, 0.06, 0.06]
    init_parent: table
    init_pose: {at: [0.27, -0.12]}
    color: [0.25, 0.45, 0.85]
  - name: R5
    kind: block
    size: [0.06, 0.06, 0.06]
    init_parent: table
    init_pose: {at: [0.09, 0.16]}
    color: [0.25, 0.45, 0.85]

goal:
  parents: {L1: goal_left, R1: L1, L2: R1, R2: L2}
  robots: {Q: free, W: free}

actions:
  pick: {stacks: true}
  place: {}

# The thesis' placement model (each object's centre over its direct support), declared so
# that the figures stay comparable; a new problem file defaults to placement: stable.
settings:
  placement: centre
