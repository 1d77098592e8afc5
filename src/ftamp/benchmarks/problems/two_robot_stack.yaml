# Two-robot stacking (thesis, "Example domain" of the Factored-NLP planner chapter): Pandas Q and W
# as in rai's pandasTable.g (bases at (-0.4, -0.3) and (0.4, -0.3) on the 2.3 x 1.24 m table whose
# top is at z = 0.6, both turned 90 degrees about z), blocks A and B; goal: B stacked on A.
# A (x = 0.75) is 1.2 m from Q's base, out of Q's ~0.85 m reach, and 0.57 m from W's; B (x = -0.75)
# is 0.57 m from Q and 1.2 m from W. So <pick B with Q, place B on A> is infeasible, while
# <pick B with Q, hand B over to W, place B on A> is feasible (handover near x = 0).
# Schema: see pick_place.yaml and the docstring of ftamp.scene.loader.
format: ftamp-problem/1
name: two_robot_stack
description: >-
  Two Pandas (Q left, W right) on the lab table; B (near Q) must be stacked on A (near W).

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

objects:
  - name: A
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: table
    init_pose: {at: [0.75, 0.15]}
    color: [1.0, 0.5, 0.0]
  - name: B
    kind: block
    size: [0.06, 0.15, 0.09]
    init_parent: table
    init_pose: {at: [-0.75, 0.15]}
    color: [0.2, 0.4, 1.0]

goal:
  parents: {B: A}

actions:
  pick: {}
  place: {}
  handover: {}

# The thesis' placement model (each object's centre over its direct support), declared so
# that the figures stay comparable; a new problem file defaults to placement: stable.
settings:
  placement: centre
