# Transfer with obstacles (thesis ch. 7, benchmark problem 5, "transfer-obs"): the block is too
# small to hand over; it goes through the auxiliary table, now in the middle and cluttered.
#
# The authors' scene folder has no file for this problem; it is built from meta_transfer
# (their transfer_easy.g: Pandas Q left at (-0.4, -0.3), W right at (0.4, -0.3) on rai's
# pandasTable, top at z = 0.6; the red goal table 0.3 x 0.3 m at (-1.0, 0.2); the lab block
# 0.06 x 0.15 x 0.09 m at (0.8, 0.0), turned 90 deg) and the thesis' text ("the table is
# cluttered with obstacles, and the auxiliary table is situated in the middle").
# Choices of this file:
# * the auxiliary table: 0.4 x 0.3 m centred at (0.0, 0.15), 0.6 m from both bases, so both
#   arms reach all of it (no joint reasoning about where to put the block for the other arm);
# * the clutter: three 0.1 x 0.1 x 0.09 m obstacles standing on it in the pattern of the
#   authors' cluttered table (table_experiment_size_20_obs.g: at (0, 0), (0.1, 0.1),
#   (-0.1, -0.1) from its centre), so that the block (and the hand above it) fits only in the
#   gaps around them;
# * tables are pads 2 cm thick on the lab table (top at z = 0.62); grasps top only (as in
#   meta_transfer: a 0.15 m block cannot be handed over); places only on the auxiliary and
#   the red table.
# Plans: the 3-action handover plan is infeasible; the solution is <pick block1 W, place
# block1 W aux_table, pick block1 Q aux_table, place block1 Q red_table>.
format: ftamp-problem/1
name: meta_transfer_obs
description: >-
  Two Pandas; a block too small to hand over must reach the far red table through the small
  auxiliary table in the middle, cluttered with three obstacles.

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
    size: [0.4, 0.3, 0.02]
    pose: {xyz: [0.0, 0.15, 0.61]}
    color: [0.1, 0.9, 0.1]
  - name: red_table
    size: [0.3, 0.3, 0.02]
    pose: {xyz: [-1.0, 0.2, 0.61]}
    color: [0.9, 0.1, 0.1]

obstacles:
  - name: obs1
    size: [0.1, 0.1, 0.09]
    pose: {xyz: [0.0, 0.15, 0.665]}
    color: [0.6, 0.6, 0.6]
  - name: obs2
    size: [0.1, 0.1, 0.09]
    pose: {xyz: [0.1, 0.25, 0.665]}
    color: [0.6, 0.6, 0.6]
  - name: obs3
    size: [0.1, 0.1, 0.09]
    pose: {xyz: [-0.1, 0.05, 0.665]}
    color: [0.6, 0.6, 0.6]

objects:
  - name: block1
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: table
    init_pose: {at: [0.8, 0.0], yaw_deg: 90}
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
