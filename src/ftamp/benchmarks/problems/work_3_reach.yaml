# Work_3, reach variant: the layout before work_3.yaml was rebuilt to the thesis' plan length.
# Easier than the thesis' Work_3: the shortest feasible plan has 5 actions (thesis N = 6), because
# the stick lies 0.61 m from R, so R picks it itself instead of taking it from Q. Kept as a problem
# of its own; its figures are not comparable with the thesis' Work_3.
#
# Work_3 (thesis ch. 5, Factored-NLP Planner, 'Workshop': "four robots and a stick that can be
# grasped and used as a tool to reach blocks"; thesis N0/N = 4/6). A two-block tower on Q's pad.
#
# Scene (shared by the Work problems; ftamp's own layout after rai's workshopTable.g: lab blocks
# 0.06 x 0.15 x 0.09, a capsule stick 0.5 x 0.02): a 3.0 x 2.0 m workshop table (top z = 0.6)
# with four Pandas at its corners facing the centre: Q (-1.1, -0.7), W (1.1, -0.7),
# E (1.1, 0.7), R (-1.1, 0.7). The centre region is >= 1.0 m from every base (Panda reach ~0.8 m
# at table height): blocks there are reached only by pushing them with the stick (push objects:
# the blocks). Pads pad_q / pad_w / pad_e / pad_r (0.12 x 0.2, flush with the table top), 0.55 m
# in front of each robot; the stick lies in front of Q.
# One block, block1, lies in the unreachable centre (-0.1, 0): the thesis' N = N0 + 2 (N0 + 3
# for Work_5) means one push per problem (pick the stick, push); the other blocks lie at the
# table's edge, 0.65 m from one robot: block2 next to Q, block3 next to R, block4 next to W.
# (An earlier layout put every block in the centre: 2-4 pushes and stick handovers per problem,
# far harder than the thesis' Work problems.) Our push takes two actions (push_start, push_end).
# Goal: block1 -> pad_q, block2 -> block1
# N0 = 4 (optimal discrete plan, Fast Downward astar(hmax); the discrete model does not know
# reach, so N0 picks the far blocks directly, as the thesis' N0): <pick block1 Q block1_init, place block1 Q pad_q, pick block2 Q block2_init, place block2 Q block1>
format: ftamp-problem/1
name: work_3_reach
description: >-
  Goal: block1 on pad_q, block2 on block1.

robots:
  - {name: Q, kind: panda, base: {xyz: [-1.1, -0.7, 0.6], yaw_deg: 32}}
  - {name: W, kind: panda, base: {xyz: [1.1, -0.7, 0.6], yaw_deg: 148}}
  - {name: E, kind: panda, base: {xyz: [1.1, 0.7, 0.6], yaw_deg: -148}}
  - {name: R, kind: panda, base: {xyz: [-1.1, 0.7, 0.6], yaw_deg: -32}}

surfaces:
  - {name: table, size: [3.0, 2.0, 0.1], pose: {xyz: [0.0, 0.0, 0.55]}, color: [0.8, 0.8, 0.8]}
  - {name: pad_q, size: [0.12, 0.2, 0.01], pose: {xyz: [-0.63, -0.41, 0.595]}, color: [0.1, 0.1, 0.9]}
  - {name: pad_w, size: [0.12, 0.2, 0.01], pose: {xyz: [0.63, -0.41, 0.595]}, color: [0.9, 0.1, 0.1]}
  - {name: pad_e, size: [0.12, 0.2, 0.01], pose: {xyz: [0.63, 0.41, 0.595]}, color: [0.9, 0.9, 0.1]}
  - {name: pad_r, size: [0.12, 0.2, 0.01], pose: {xyz: [-0.63, 0.41, 0.595]}, color: [0.1, 0.9, 0.1]}

objects:
  - {name: block1, kind: block, size: [0.06, 0.15, 0.09], init_parent: table, init_pose: {at: [-0.1, 0.0]}, color: [0.6, 0.6, 0.8]}
  - {name: block2, kind: block, size: [0.06, 0.15, 0.09], init_parent: table, init_pose: {at: [-0.45, -0.75]}, color: [0.8, 0.6, 0.8]}
  - {name: block3, kind: block, size: [0.06, 0.15, 0.09], init_parent: table, init_pose: {at: [-0.45, 0.75]}, color: [0.8, 0.6, 0.6]}
  - {name: block4, kind: block, size: [0.06, 0.15, 0.09], init_parent: table, init_pose: {at: [0.45, -0.75]}, color: [0.6, 0.8, 0.6]}
  - {name: stick, kind: stick, size: [0.5, 0.02], init_parent: table, init_pose: {at: [-0.75, -0.05], yaw_deg: 90}, color: [0.6, 0.4, 0.2]}

goal:
  parents: {block1: pad_q, block2: block1}

actions:
  pick: {}
  place: {}
  handover: {}
  push: {objects: [block1, block2, block3, block4]}

# The thesis' placement model (each object's centre over its direct support), declared so
# that the figures stay comparable; a new problem file defaults to placement: stable.
settings:
  placement: centre
