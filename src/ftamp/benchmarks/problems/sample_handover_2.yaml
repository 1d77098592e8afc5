# Handover scenario, instance 2 of 8 (thesis ch. 6, "Scenarios": Handover, fig.
# keyframes-handover and instances-handover). What follows the thesis: two 7-DOF Pandas, Q picks
# the box B, hands it over to W, W places it on the red goal pad; two-finger grasps; dark-brown
# obstacles constrain the grasps and the handover; the 8 instances differ in obstacle (and box /
# goal) placement so that the cost and success of the sampling operations, and with them the
# best assignment order, differ. The fixed plan below is the one the sampler uses by default
# (`ftamp sample sample_handover_2`).
# What this file chooses (the thesis gives no coordinates): the arms and table of
# two_robot_stack.yaml (bases at (-0.4, -0.3) and (0.4, -0.3), top at z = 0.6, facing +y), the
# lab block 6 x 15 x 9 cm (two-finger grasps close across its 6 cm side), a 20 x 20 cm goal pad
# 1.1 m or more from Q's base (out of Q's reach: the handover is needed), and in this instance
# a roof 7 cm over the goal pad (W cannot place the box with a vertical top grasp, which
# constrains its handover grasp) and a 25 cm wall.
# Our keyframe NLP has 9 variables, not the thesis' 7: the idle arm of the first and last
# keyframes (W_1, Q_3) is free, and the box's final pose B_3 on the pad has 3 free DOF where the
# thesis' p is the handover pose (here implied by the handover's Kin factor); see docs/sampling.md.
format: ftamp-problem/1
name: sample_handover_2
description: >-
  Handover (sampling), instance 2: a roof 7 cm over the goal pad.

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
  - name: goal
    size: [0.2, 0.2, 0.02]
    pose: {xyz: [0.7, 0.15, 0.61]}
    color: [1.0, 0.0, 0.0]

obstacles:
  - name: roof
    size: [0.24, 0.17, 0.02]
    pose: {xyz: [0.7, 0.15, 0.77]}
    color: [0.4, 0.26, 0.13]
  - name: wall
    size: [0.04, 0.5, 0.25]
    pose: {xyz: [0.0, 0.25, 0.725]}
    color: [0.4, 0.26, 0.13]

objects:
  - name: B
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: table
    init_pose: {at: [-0.7, 0.15]}
    color: [0.1, 0.7, 0.2]

goal:
  parents: {B: goal}

actions:
  pick: {robots: [Q]}
  handover: {}
  place: {robots: [W], targets: [goal]}

# the sampler's default plan (top-level `plan`, docs/problem_format.md)
plan: [pick B Q B_init, handover B Q W, place B W goal]

settings:
  placement: centre    # the thesis' placement model, as every built-in file
  grasps: {B: [two_finger]}
