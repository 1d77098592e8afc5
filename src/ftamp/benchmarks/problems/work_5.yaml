# Work_5 (thesis ch. 5, Factored-NLP Planner, 'Workshop': "four robots and a stick that can be
# grasped and used as a tool to reach blocks"; thesis N0/N = 8/11). A four-block tower on R's pad.
#
# Scene (shared by the Work problems; ftamp's own layout after rai's workshopTable.g: lab blocks
# 0.06 x 0.15 x 0.09, a capsule stick 0.5 x 0.02): a 3.0 x 2.0 m workshop table (top z = 0.6)
# with four Pandas at its corners facing the centre: Q (-1.1, -0.7), W (1.1, -0.7),
# E (1.1, 0.7), R (-1.1, 0.7). The centre region is >= 1.0 m from every base (Panda reach ~0.8 m
# at table height): blocks there are reached only by pushing them with the stick (push objects:
# the blocks). Pads pad_q / pad_w / pad_e / pad_r (0.12 x 0.2, flush with the table top), 0.55 m
# in front of each robot. In Work_5 the stick lies at (-0.6, 0.9) along x, beside R: its nearest
# point is 0.3 m from R and >= 1.46 m from Q and E, so only R picks it up.
# One block, block1, lies in the unreachable centre (-0.1, 0): the thesis' N = N0 + 2 (N0 + 3
# for Work_5) means one push per problem with a handover of the stick; the other blocks lie at the
# table's edge or beside a pad, 0.5-0.6 m from R: block2 (-0.45, 0.75), block3 (-0.45, 0.45),
# block4 (-0.85, 0.25).
# (An earlier layout put every block in the centre: 2-4 pushes and stick handovers per problem,
# far harder than the thesis' Work problems.) Our push takes two actions (push_start, push_end).
# Goal: block1 -> pad_r, block2 -> block1, block3 -> block2, block4 -> block3, every hand free
# N0 = 8 (optimal discrete plan, Fast Downward astar(hmax); the discrete model does not know
# reach, so N0 picks the far blocks directly, as the thesis' N0): <pick block1 Q block1_init,
# place block1 Q pad_r, pick block2 Q block2_init, place block2 Q block1, pick block3 Q
# block3_init, place block3 Q block2, pick block4 Q block4_init, place block4 Q block3>
# Thesis plan length N = 11 (rebuilt to it; in the earlier layout, work_5_reach, Q picks the
# stick itself, and its last block, block4, lies beside Q, who reaches the tower's top: 10
# actions): only Q can push block1 onto pad_r (the push goes towards R, and a push never pulls),
# and only R reaches the stick; R stacks the three blocks beside it, and Q puts the stick down at
# the end, since the goal asks for every hand free (the thesis' N0 + 3; N0 is unchanged by it):
# <pick stick R stick_init, handover stick R Q, push_start block1 Q stick block1_init,
# push_end block1 Q stick pad_r, pick block2 R, place block2 R block1, pick block3 R,
# place block3 R block2, pick block4 R, place block4 R block3, place stick Q table>.
format: ftamp-problem/1
name: work_5
description: >-
  Goal: tower block4 / block3 / block2 / block1 on pad_r, every hand free.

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
  - {name: block2, kind: block, size: [0.06, 0.15, 0.09], init_parent: table, init_pose: {at: [-0.45, 0.75]}, color: [0.8, 0.6, 0.8]}
  - {name: block3, kind: block, size: [0.06, 0.15, 0.09], init_parent: table, init_pose: {at: [-0.45, 0.45]}, color: [0.8, 0.6, 0.6]}
  - {name: block4, kind: block, size: [0.06, 0.15, 0.09], init_parent: table, init_pose: {at: [-0.85, 0.25]}, color: [0.6, 0.8, 0.6]}
  - {name: stick, kind: stick, size: [0.5, 0.02], init_parent: table, init_pose: {at: [-0.6, 0.9]}, color: [0.6, 0.4, 0.2]}

goal:
  parents: {block1: pad_r, block2: block1, block3: block2, block4: block3}
  robots: {Q: free, W: free, E: free, R: free}

actions:
  pick: {}
  place: {}
  handover: {}
  push: {objects: [block1, block2, block3, block4]}

# The thesis' placement model (each object's centre over its direct support), declared so
# that the figures stay comparable; a new problem file defaults to placement: stable.
settings:
  placement: centre
