# Pick and Place sampling scenario (thesis ch. 6, "Pick and Place", fig. factor_graphs and
# sequence-pick-place): one Panda Q picks the box B and places it on the red goal pad. The
# thesis uses it to illustrate the sampling orders and the pruning (19 -> 8 transitions on its
# 3-variable graph t, q_1, q_2). The fixed plan below is the sampler's default
# (`ftamp sample sample_pick_place`).
# What this file chooses (the thesis gives no coordinates): the Panda and table of
# pick_place.yaml (base at (0, -0.3), table top at z = 0.6, facing +y), the lab block
# 6 x 15 x 9 cm with two-finger grasps only (as in Handover), a 20 x 20 cm goal pad 0.55 m from
# the base, and one obstacle, a 25 cm post between the box and the pad, that the arm must reach
# around. Our keyframe NLP has 4 variables (grasp B_1, Q_1, the box's pose on the pad B_2, Q_2;
# 65 -> 21 transitions): the thesis' target is a fixed pose, ours a placement with 3 free DOF.
format: ftamp-problem/1
name: sample_pick_place
description: >-
  Pick-and-place sampling scenario: Q moves B from the table to the goal pad around a post.

robots:
  - name: Q
    kind: panda
    base: {xyz: [0.0, -0.3, 0.6], yaw_deg: 90}

surfaces:
  - name: table
    size: [2.3, 1.24, 0.1]
    pose: {xyz: [0.0, 0.0, 0.55]}
    color: [0.8, 0.8, 0.8]
  - name: goal
    size: [0.2, 0.2, 0.02]
    pose: {xyz: [0.35, 0.15, 0.61]}
    color: [1.0, 0.0, 0.0]

obstacles:
  - name: post
    size: [0.05, 0.05, 0.25]
    pose: {xyz: [0.0, 0.2, 0.725]}
    color: [0.4, 0.26, 0.13]

objects:
  - name: B
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: table
    init_pose: {at: [-0.3, 0.1]}
    color: [0.1, 0.7, 0.2]

goal:
  parents: {B: goal}

actions:
  pick: {robots: [Q]}
  place: {targets: [goal]}

# the sampler's default plan (top-level `plan`, docs/problem_format.md)
plan: [pick B Q B_init, place B Q goal]

settings:
  placement: centre    # the thesis' placement model, as every built-in file
  grasps: {B: [two_finger]}
