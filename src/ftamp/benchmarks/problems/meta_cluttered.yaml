# Blocks on a cluttered table (thesis ch. 7, benchmark problem 2, "cluttered"): both blocks must
# go onto a larger red table with three obstacles in the middle.
#
# Follows the authors' scene table_experiment.g with table_experiment_size_20_obs.g (experiment
# problem1o_20.cfg, goal "(on goal_table block1) (on goal_table block2)"): one Panda of rai's
# pandasTable-calibrated-onlyone (the right arm; the lab convention of these files: W at
# (0.4, -0.3) on the 2.3 x 1.24 m table, top at z = 0.6, turned 90 deg so the arm faces +y);
# the goal table 0.22 x 0.22 m at (0.4, 0.2) (red); on it the obstacles obs_1..obs_3,
# 0.1 x 0.1 x 0.09 m, at (0, 0), (0.1, 0.1), (-0.1, -0.1) from its centre; the lab blocks
# 0.06 x 0.15 x 0.09 m at (0.8, 0.0) and (0.8, 0.2), turned 90 deg (long side along x).
# Choices of this file:
# * the red table is a pad 2 cm thick standing on the lab table (top at z = 0.62), as in the
#   Lab problems; the obstacles stand on it (their centres at z = 0.665);
# * placement: centre (each block's centre over the pad). The obstacles leave two free
#   corners, at (+0.08, -0.08) and (-0.08, +0.08) from the pad's centre; each holds one
#   block (overhanging the pad), so the two places hardly depend on each other (the thesis:
#   no joint reasoning needed), but the hand and the blocks must clear the obstacles;
# * places only on the red table (the lab table is no target).
# Solution: <pick, place> for each block, in either order (4 actions).
format: ftamp-problem/1
name: meta_cluttered
description: >-
  One Panda (W); two lab blocks must go onto a 22 x 22 cm red table with three obstacles in the
  middle.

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
    size: [0.22, 0.22, 0.02]
    pose: {xyz: [0.4, 0.2, 0.61]}
    color: [0.9, 0.1, 0.1]

obstacles:
  - name: obs1
    size: [0.1, 0.1, 0.09]
    pose: {xyz: [0.4, 0.2, 0.665]}
    color: [0.6, 0.6, 0.6]
  - name: obs2
    size: [0.1, 0.1, 0.09]
    pose: {xyz: [0.5, 0.3, 0.665]}
    color: [0.6, 0.6, 0.6]
  - name: obs3
    size: [0.1, 0.1, 0.09]
    pose: {xyz: [0.3, 0.1, 0.665]}
    color: [0.6, 0.6, 0.6]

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
