# Hanoi-Tower (thesis ch. 5, real world): Hanoi logic constraints, 12 actions (9.4 s in the thesis).
#
# Scene: the lab of lab_1.yaml (Pandas Q, W on the 2.3 x 1.24 m table) with three pegs, 0.04 x
# 0.04 m pads at (0, -0.05), (0, 0.15), (0, 0.35) (0.47 / 0.60 / 0.76 m from each base: both
# arms reach all of them, disks at most 0.2 m above the table). A peg holds one disk directly
# (a disk's centre must be over the pad; two disks 0.06 m wide need centres >= 0.07 m apart, more
# than the pad's diagonal 0.057 m), which `place: capacity` states as well. Disks: blocks 0.06 m
# wide (the gripper closes on that side) and 0.06 m high, 0.18 / 0.14 / 0.10 m long (large,
# medium, small), turned 90 deg about z like the lab blocks. Not lower: the grasp's tool point
# is 0.02 m below the top face and the fingertips reach below it, so a 0.05 m disk cannot be
# lifted off another without the fingers entering the disk below (W picking small off the
# initial stack: 0 of 10 random starts feasible at 0.05 m, fingers 5.6 mm inside medium;
# 10 of 10 at 0.06 m).
#
# Start: large on peg_a, medium on large, small on medium. Goal: large on peg_c, small on large,
# medium on small. Rules: only the top disk is picked (pick top_only; the discrete model also needs
# clear_ for that), disks go only on pegs or on disks, and a peg holds one disk directly. One arm
# (W) moves the disks: with both arms a disk held in one gripper serves as a fourth peg (and
# today's discrete model even lets a disk be placed on a disk held in the other gripper), which
# shortens the puzzle to 8 actions.
# Deviation from the classical puzzle: ftamp-problem/1 cannot say "only smaller on larger" (place
# targets are not per object), so the Hanoi logic here is top-only + one disk per peg + no table;
# the goal is chosen so that these rules force the thesis' 12 actions (6 moves): large must reach
# peg_c while peg_c is empty, so small and medium both leave peg_a without using peg_c, i.e. both
# end on peg_b (small on the peg, medium on small); medium must then go back to peg_a before
# small can move: small -> peg_b, medium -> small, large -> peg_c, medium -> peg_a,
# small -> large, medium -> small. 6 moves (breadth-first search over the 3-disk states: no
# shorter plan) = N = 12 pick/place actions.
# N0 = 12: the SAS+ model encodes capacity 1 as a clear_<peg> variable (measured with
# Fast Downward astar-hmax).
# Schema: see pick_place.yaml and the docstring of ftamp.scene.loader.
format: ftamp-problem/1
name: hanoi_tower
description: >-
  Two Pandas (W moves the disks), three pegs and three disks: rebuild the tower on the third peg
  with the two top disks swapped; top-only picks and one disk per peg.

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
  - name: peg_a
    size: [0.04, 0.04, 0.02]
    pose: {xyz: [0.0, -0.05, 0.61]}
    color: [0.1, 0.9, 0.1]
  - name: peg_b
    size: [0.04, 0.04, 0.02]
    pose: {xyz: [0.0, 0.15, 0.61]}
    color: [0.1, 0.1, 0.9]
  - name: peg_c
    size: [0.04, 0.04, 0.02]
    pose: {xyz: [0.0, 0.35, 0.61]}
    color: [0.9, 0.1, 0.1]

objects:
  - name: large
    kind: block
    size: [0.06, 0.18, 0.06]
    init_parent: peg_a
    init_pose: {at: [0.0, 0.0], yaw_deg: 90}
    color: [0.9, 0.1, 0.1]
  - name: medium
    kind: block
    size: [0.06, 0.14, 0.06]
    init_parent: large
    init_pose: {at: [0.0, 0.0], yaw_deg: 90}
    color: [0.1, 0.8, 0.2]
  - name: small
    kind: block
    size: [0.06, 0.10, 0.06]
    init_parent: medium
    init_pose: {at: [0.0, 0.0], yaw_deg: 90}
    color: [0.1, 0.2, 0.9]

goal:
  parents: {large: peg_c, small: large, medium: small}
  robots: {Q: free, W: free}

actions:
  pick: {robots: [W], top_only: true}
  place:
    robots: [W]
    targets: [peg_a, peg_b, peg_c, large, medium, small]   # never the bare table
    capacity: {peg_a: 1, peg_b: 1, peg_c: 1}

# The thesis' placement model (each object's centre over its direct support), declared so
# that the figures stay comparable; a new problem file defaults to placement: stable.
settings:
  placement: centre
