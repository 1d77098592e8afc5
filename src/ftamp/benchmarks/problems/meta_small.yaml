# Blocks on a small table (thesis ch. 7, benchmark problem 1, "small"): both blocks must go onto
# a red table so small that they fit on it only when placed precisely, side by side.
#
# Follows the authors' scene table_experiment.g with table_experiment_size_07.g (experiment
# problem1_07.cfg, goal "(on goal_table block1) (on goal_table block2)"): one Panda of rai's
# pandasTable-calibrated-onlyone (the right arm; the lab convention of these files: W at
# (0.4, -0.3) on the 2.3 x 1.24 m table, top at z = 0.6, turned 90 deg so the arm faces +y);
# the goal table 0.07 x 0.07 m at (0.4, 0.2) (red); the lab blocks 0.06 x 0.15 x 0.09 m at
# (0.8, 0.0) and (0.8, 0.2), turned 90 deg (long side along x).
# Choices of this file:
# * the red table is a pad 2 cm thick standing on the lab table (top at z = 0.62), as in the
#   Lab problems; placement: centre (each block's centre over the pad), so two 6 cm wide blocks
#   with the 1 cm collision margin need their centres at least 7 cm apart in any orientation:
#   on a 7 cm pad (centres within +-3.5 cm) only near opposite edges or corners (a first block
#   placed anywhere else leaves no room for the second: conditional sampling fails where joint
#   optimisation does not);
# * places only on the red table (the lab table is no target).
# Reach: the blocks are 0.5 and 0.58 m from W's base, the red table 0.5 m.
# Solution: <pick, place> for each block, in either order (4 actions).
format: ftamp-problem/1
name: meta_small
description: >-
  One Panda (W); two lab blocks must both fit on a 7 x 7 cm red table, which needs precise,
  joint placement.

robots:
  - name: W
    kind: panda
    base: {xyz: [0.4, -0.3, 0.6], yaw_deg: 90}

surfaces:
  - name: table
    size: [2.3, 1.24, 0.1]
    pose: {xyz: [0.0, 0.0, 0.55]}
    color: [0.8, 0.8, 0.8]
  - name: red_table
    size: [0.07, 0.07, 0.02]
    pose: {xyz: [0.4, 0.2, 0.61]}
    color: [0.9, 0.1, 0.1]

objects:
  - name: block1
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: table
    init_pose: {at: [0.8, 0.0], yaw_deg: 90}
    color: [0.6, 0.6, 0.8]
  - name: block2
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: table
    init_pose: {at: [0.8, 0.2], yaw_deg: 90}
    color: [0.8, 0.6, 0.8]

goal:
  parents: {block1: red_table, block2: red_table}
  robots: {W: free}

actions:
  pick: {}
  place: {targets: [red_table]}

# The thesis' placement model (each object's centre over its direct support), declared so
# that the figures stay comparable; a new problem file defaults to placement: stable.
settings:
  placement: centre
