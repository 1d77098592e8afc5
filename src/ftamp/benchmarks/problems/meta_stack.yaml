# Stacking blocks (thesis ch. 7, benchmark problem 6, "stack"): build a tower of two blocks on a
# small red table hemmed in by obstacles.
#
# Follows the authors' scene table_experiment.g with table_experiment_size_10_obs.g (experiment
# problem1o_stack_10.cfg, goal "(on goal_table block1) (on block1 block2)"): one Panda of rai's
# pandasTable-calibrated-onlyone (the right arm; the lab convention of these files: W at
# (0.4, -0.3) on the 2.3 x 1.24 m table, top at z = 0.6, turned 90 deg so the arm faces +y);
# the goal table 0.10 x 0.10 m at (0.4, 0.2) (red); the obstacles obs_1..obs_3,
# 0.1 x 0.1 x 0.09 m, at (0.1, -0.05), (0.1, 0.1), (-0.12, -0.1) from its centre, their bottoms
# at the level of its top; the lab blocks 0.06 x 0.15 x 0.09 m at (0.8, 0.0) and (0.8, 0.2),
# turned 90 deg (long side along x).
# Choices of this file:
# * the red table is a pad 2 cm thick standing on the lab table (top at z = 0.62), as in the
#   Lab problems; the obstacles hang at the authors' height beside it (bottom at z = 0.62,
#   centre at 0.665), touching the pad's edge (obs1, obs2) or not (obs3);
# * placement: centre (block1's centre over the pad, block2's over block1's top); the 0.15 m
#   block on the 0.10 m pad must be turned so that it clears the obstacles on the right and
#   at the back-left corner, and the hand placing block2 must clear them too;
# * places on the red table and on either block (the lab table is no target).
# Solution: <pick block1 W, place block1 W red_table, pick block2 W, place block2 W block1>.
format: ftamp-problem/1
name: meta_stack
description: >-
  One Panda (W); build the tower block2 on block1 on a 10 x 10 cm red table hemmed in by three
  obstacles.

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
    size: [0.10, 0.10, 0.02]
    pose: {xyz: [0.4, 0.2, 0.61]}
    color: [0.9, 0.1, 0.1]

obstacles:
  - name: obs1
    size: [0.1, 0.1, 0.09]
    pose: {xyz: [0.5, 0.15, 0.665]}
    color: [0.6, 0.6, 0.6]
  - name: obs2
    size: [0.1, 0.1, 0.09]
    pose: {xyz: [0.5, 0.3, 0.665]}
    color: [0.6, 0.6, 0.6]
  - name: obs3
    size: [0.1, 0.1, 0.09]
    pose: {xyz: [0.28, 0.1, 0.665]}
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
  parents: {block1: red_table, block2: block1}
  robots: {W: free}

actions:
  pick: {}
  place: {targets: [red_table, block1, block2]}

# The thesis' placement model (each object's centre over its direct support), declared so
# that the figures stay comparable; a new problem file defaults to placement: stable.
settings:
  placement: centre
