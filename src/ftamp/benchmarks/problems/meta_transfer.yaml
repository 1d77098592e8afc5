# Transfer (thesis ch. 7, benchmark problem 4, "transfer"): the block is too small to be handed
# over, so it must go through the large auxiliary table, of which each robot reaches only a part.
#
# Follows the authors' scene transfer_easy.g (experiment transfer_try1.cfg, goal
# "(on goal3_table block1)"): two Pandas of rai's pandasTable (the lab convention of these
# files: Q left at (-0.4, -0.3), W right at (0.4, -0.3), on the 2.3 x 1.24 m table, top at
# z = 0.6, turned 90 deg so the arms face +y); the auxiliary table goal1_table 0.9 x 0.7 m
# centred at (0.6, 0.2); the goal table goal3_table 0.3 x 0.3 m at (-1.0, 0.2) (red here); the
# lab block 0.06 x 0.15 x 0.09 m at (0.8, 0.0), turned 90 deg (long side along x).
# Choices of this file:
# * the tables are pads 2 cm thick standing on the lab table (top at z = 0.62), as in the Lab
#   problems; the block's start (0.8, 0.0) lies over the auxiliary table, so it starts on it,
#   at (0.2, -0.2) from its centre;
# * grasps: top only (the block is held from above, as in the authors' scenes). Two top grasps
#   on a 0.15 m block leave no room for two Panda hands: the handover is geometrically
#   infeasible (its minimal infeasible subgraph: the two grasps, the hands' collision and the
#   handover's Kin); the 0.21 m block of meta_handover can be handed over;
# * places only on the auxiliary and the red table (the lab table is no target).
# Reach (top-down at table height about 0.8 m): W reaches the block (0.5 m) and all of the
# auxiliary table but not the red table (1.44 m); Q reaches the red table (0.67 m) and only
# the auxiliary table's left strip (x <= ~0.3), not the block's start (1.24 m).
# Plans: <pick W, place W red_table> (2, out of reach) and <pick W, handover W Q, place Q
# red_table> (3, the block is too small) are infeasible; the solution is the 4-action
# <pick block1 W, place block1 W aux_table, pick block1 Q, place block1 Q red_table>, with the
# place on the auxiliary table needing to be where Q can pick it again (joint reasoning).
format: ftamp-problem/1
name: meta_transfer
description: >-
  Two Pandas; a block too small to hand over must reach the far red table through the large
  auxiliary table, of which each arm reaches only a part.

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
  - name: aux_table
    size: [0.9, 0.7, 0.02]
    pose: {xyz: [0.6, 0.2, 0.61]}
    color: [0.1, 0.9, 0.1]
  - name: red_table
    size: [0.3, 0.3, 0.02]
    pose: {xyz: [-1.0, 0.2, 0.61]}
    color: [0.9, 0.1, 0.1]

objects:
  - name: block1
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: aux_table
    init_pose: {at: [0.2, -0.2], yaw_deg: 90}
    color: [0.6, 0.6, 0.8]

goal:
  parents: {block1: red_table}
  robots: {Q: free, W: free}

actions:
  pick: {}
  place: {targets: [aux_table, red_table]}
  handover: {}

# The thesis' placement model (each object's centre over its direct support), declared so
# that the figures stay comparable; a new problem file defaults to placement: stable.
settings:
  placement: centre
  grasps: {block1: [top]}
