# Block on an occupied table (thesis ch. 7, benchmark problem 7, "occupied"): block1 must go
# onto a small red table on which block2 already stands, so block2 must be moved away first.
#
# Follows the authors' scene env_move_away_easy_small.g (on env_move_away_easy.g; experiment
# problem_move_away_1_small.cfg, goal "(on goal_table block1)"): one Panda of rai's
# pandasTable-calibrated-onlyone (the right arm; the lab convention of these files: W at
# (0.4, -0.3) on the 2.3 x 1.24 m table, top at z = 0.6, turned 90 deg so the arm faces +y);
# the goal table 0.10 x 0.10 m at (0.4, 0.2) (red); the lab blocks 0.06 x 0.15 x 0.09 m,
# block1 at (0.8, 0.0) and block2 at (0.4, 0.2), on the goal table, both turned 90 deg (long
# side along x).
# Choices of this file:
# * the red table is a pad 2 cm thick standing on the lab table (top at z = 0.62), as in the
#   Lab problems; block2 starts on it, at its centre;
# * placement: centre. With block2 at the pad's centre no 6 cm wide block1 fits with its
#   centre over the 10 cm pad and 1 cm from block2: <pick block1, place block1 red_table> is
#   geometrically infeasible (its conflict: the Pose of block1 on the pad, block2 fixed at its
#   start and their collision). The discrete model does not know it (surfaces have no
#   capacity here), so the task planner proposes that 2-action plan first;
# * places on the lab table and the red table.
# Solution: <pick block2 W, place block2 W table, pick block1 W, place block1 W red_table>.
format: ftamp-problem/1
name: meta_occupied
description: >-
  One Panda (W); block2 occupies the small red table, so it must be moved to the table before
  block1 can be placed there.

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
    init_parent: red_table
    init_pose: {at: [0.0, 0.0], yaw_deg: 90}
    color: [0.8, 0.6, 0.8]

goal:
  parents: {block1: red_table}
  robots: {W: free}

actions:
  pick: {}
  place: {targets: [table, red_table]}

# The thesis' placement model (each object's centre over its direct support), declared so
# that the figures stay comparable; a new problem file defaults to placement: stable.
settings:
  placement: centre
