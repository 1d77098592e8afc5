# Handover (thesis ch. 7, benchmark problem 3, "handover"): only a handover brings the block to
# the red table, and the handover demands precise grasps so that the two hands do not collide.
#
# Follows the authors' scene transfer_easyX_25.g (experiment handover_try1_25.cfg, goal
# "(on goal3_table block1)"): two Pandas of rai's pandasTable (the lab convention of these
# files: Q left at (-0.4, -0.3), W right at (0.4, -0.3), on the 2.3 x 1.24 m table, top at
# z = 0.6, turned 90 deg so the arms face +y); the goal table goal3_table 0.3 x 0.3 m at
# (-1.0, 0.2) (red here); block1 0.06 x 0.21 x 0.09 m at (0.8, 0.0), turned 90 deg (long side
# along x). (transfer_easyX.g has a 0.3 m block: with it every policy hands over easily.)
# Choices of this file:
# * the red table is a pad 2 cm thick standing on the lab table (top at z = 0.62), as in the
#   Lab problems;
# * grasps: top only (held from above, as in the authors' scenes). Two top grasps fit on the
#   0.21 m block only near its two ends, the hands turned so that they clear each other:
#   about one NLP in three of the handover plan fails (the 0.15 m block of meta_transfer
#   cannot be handed over at all);
# * places only on the red table (the lab table is no target): the handover is the only way.
# Reach (top-down at table height about 0.8 m): W reaches the block (0.5 m), not the red table
# (1.44 m); Q reaches the red table (0.67 m), not the block (1.24 m).
# Solution: <pick block1 W, handover block1 W Q, place block1 Q red_table> (3 actions).
format: ftamp-problem/1
name: meta_handover
description: >-
  Two Pandas; a 0.21 m block must pass from the right arm to the left one by a handover with
  precise grasps.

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
  - name: red_table
    size: [0.3, 0.3, 0.02]
    pose: {xyz: [-1.0, 0.2, 0.61]}
    color: [0.9, 0.1, 0.1]

objects:
  - name: block1
    kind: block
    size: [0.06, 0.21, 0.09]
    init_parent: table
    init_pose: {at: [0.8, 0.0], yaw_deg: 90}
    color: [0.6, 0.6, 0.8]

goal:
  parents: {block1: red_table}
  robots: {Q: free, W: free}

actions:
  pick: {}
  place: {targets: [red_table]}
  handover: {}

# The thesis' placement model (each object's centre over its direct support), declared so
# that the figures stay comparable; a new problem file defaults to placement: stable.
settings:
  placement: centre
  grasps: {block1: [top]}
