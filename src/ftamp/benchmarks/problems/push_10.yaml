# Push_10 (thesis ch. 4, Diverse Planning for LGP, benchmark 'Push': "the robots can pick and
# place blocks and balls, pick up sticks, and use them as tools to push balls"). Blocks may be pushed too: A into the middle area (by a push or a pick and place).
#
# Scene (shared by the Push problems; ftamp's own layout, the thesis gives no coordinates): the
# Pandas Q (-0.4, -0.3) and W (0.4, -0.3) of rai's pandasTable.g on its 2.3 m wide table, made
# 2.0 m deep (top z = 0.6), arms facing +y; Panda reach ~0.8 m at table height. Balls (radius
# 0.04) start at the far side (y = 0.8..0.85), >= 1.17 m from both bases: out of direct reach
# (measured: a touch grasp of the ball is infeasible for both robots), within reach of the stick
# (capsule 0.5 x 0.02, 0.54 m long), which pushes them. (With the balls at y = 0.5, 0.89 m away,
# a touch grasp reached them at full stretch and no solution pushed.) Target areas area_l / area_r / area_m are 0.24 x 0.24 m
# regions flush with the table top (a 0.01 m box whose top is the table's: the builder lets an
# object on an area touch the table); "ball in area" is parent_ball = area (a ball can be
# pushed onto an area, not onto a block: "ball on A" needs a pick after pushing it into reach).
# Blocks 0.06 x 0.15 x 0.09 (the lab block), in reach of one robot.
# Goal: A -> area_m
# N0 = 2 (optimal discrete plan, Fast Downward astar(hmax)): <pick A Q A_init, place A Q area_m>
format: ftamp-problem/1
name: push_10
description: >-
  Goal: A in area_m; A and the ball are pushable.

robots:
  - {name: Q, kind: panda, base: {xyz: [-0.4, -0.3, 0.6], yaw_deg: 90}}
  - {name: W, kind: panda, base: {xyz: [0.4, -0.3, 0.6], yaw_deg: 90}}

surfaces:
  - {name: table, size: [2.3, 2.0, 0.1], pose: {xyz: [0.0, 0.0, 0.55]}, color: [0.8, 0.8, 0.8]}
  - {name: area_l, size: [0.24, 0.24, 0.01], pose: {xyz: [-0.55, 0.42, 0.595]}, color: [0.1, 0.1, 0.9]}
  - {name: area_r, size: [0.24, 0.24, 0.01], pose: {xyz: [0.55, 0.42, 0.595]}, color: [0.9, 0.1, 0.1]}
  - {name: area_m, size: [0.24, 0.24, 0.01], pose: {xyz: [0.0, 0.05, 0.595]}, color: [0.1, 0.9, 0.1]}

objects:
  - {name: A, kind: block, size: [0.06, 0.15, 0.09], init_parent: table, init_pose: {at: [-0.75, 0.05]}, color: [1.0, 0.5, 0.0]}
  - {name: B, kind: block, size: [0.06, 0.15, 0.09], init_parent: table, init_pose: {at: [0.75, 0.05]}, color: [0.2, 0.4, 1.0]}
  - {name: ball, kind: ball, size: 0.04, init_parent: table, init_pose: {at: [0.0, 0.8]}, color: [1.0, 1.0, 0.6]}
  - {name: stick, kind: stick, size: [0.5, 0.02], init_parent: table, init_pose: {at: [0.0, -0.12], yaw_deg: 0}, color: [0.6, 0.4, 0.2]}

goal:
  parents: {A: area_m}

actions:
  pick: {}
  place: {}
  handover: {}
  push: {objects: [A, ball]}

# The thesis' placement model (each object's centre over its direct support), declared so
# that the figures stay comparable; a new problem file defaults to placement: stable.
settings:
  placement: centre
