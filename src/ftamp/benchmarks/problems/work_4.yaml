# Work_4 (thesis ch. 5, Factored-NLP Planner, 'Workshop': "four robots and a stick that can be
# grasped and used as a tool to reach blocks"; thesis N0/N = 8/10). Every block to a pad.
#
# Scene (shared by the Work problems; ftamp's own layout after rai's workshopTable.g: lab blocks
# 0.06 x 0.15 x 0.09, a capsule stick 0.5 x 0.02): a 3.0 x 2.0 m workshop table (top z = 0.6)
# with four Pandas at its corners facing the centre: Q (-1.1, -0.7), W (1.1, -0.7),
# E (1.1, 0.7), R (-1.1, 0.7). The centre region is >= 1.0 m from every base (Panda reach ~0.8 m
# at table height): blocks there are reached only by pushing them with the stick (push objects:
# the blocks). Pads pad_q / pad_w / pad_e / pad_r (0.12 x 0.2, flush with the table top), 0.55 m
# in front of each robot. The stick lies at (-0.6, -0.9) along x, beside Q: its nearest point is
# 0.3 m from Q and >= 1.46 m from W and R, so only Q picks it up.
# One block, block1, lies in the unreachable centre (-0.1, 0): the thesis' N = N0 + 2 (N0 + 3
# for Work_5) means one push per problem with a handover of the stick; the other blocks lie at the
# table's edge, 0.65 m from one robot: block2 next to W, block3 next to E, block4 next to R.
# (An earlier layout put every block in the centre: 2-4 pushes and stick handovers per problem,
# far harder than the thesis' Work problems.) Our push takes two actions (push_start, push_end).
# Goal: block1 -> pad_q, block2 -> pad_w, block3 -> pad_e, block4 -> pad_r
# N0 = 8 (optimal discrete plan, Fast Downward astar(hmax); the discrete model does not know
# reach, so N0 picks the far blocks directly, as the thesis' N0): <pick block1 Q block1_init, pick block2 W block2_init, pick block3 E block3_init, pick block4 R block4_init, place block1 Q pad_q, place block2 W pad_w, place block3 E pad_e, place block4 R pad_r>
# Thesis plan length N = 10 (rebuilt to it; the earlier layout, where R reached the stick itself,
# is work_4_reach): only R can push block1 onto pad_q (the push goes towards Q, and a push never
# pulls: Q would have to reach around block1), and only Q reaches the stick:
# <pick stick Q stick_init, handover stick Q R, push_start block1 R stick block1_init,
# push_end block1 R stick pad_q> (4). block2, block3: W and E (2 + 2); block4: R, who holds the
# stick, pushes it onto pad_r (2).
format: ftamp-problem/1
name: work_4
description: >-
  Goal: the four blocks on the four pads.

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
  - {name: block2, kind: block, size: [0.06, 0.15, 0.09], init_parent: table, init_pose: {at: [0.45, -0.75]}, color: [0.8, 0.6, 0.8]}
  - {name: block3, kind: block, size: [0.06, 0.15, 0.09], init_parent: table, init_pose: {at: [0.45, 0.75]}, color: [0.8, 0.6, 0.6]}
  - {name: block4, kind: block, size: [0.06, 0.15, 0.09], init_parent: table, init_pose: {at: [-0.45, 0.75]}, color: [0.6, 0.8, 0.6]}
  - {name: stick, kind: stick, size: [0.5, 0.02], init_parent: table, init_pose: {at: [-0.6, -0.9]}, color: [0.6, 0.4, 0.2]}

goal:
  parents: {block1: pad_q, block2: pad_w, block3: pad_e, block4: pad_r}

actions:
  pick: {}
  place: {}
  handover: {}
  push: {objects: [block1, block2, block3, block4]}

# The thesis' placement model (each object's centre over its direct support), declared so
# that the figures stay comparable; a new problem file defaults to placement: stable.
settings:
  placement: centre
