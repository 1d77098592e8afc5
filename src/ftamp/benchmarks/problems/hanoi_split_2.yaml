# Hanoi-2, reach-split variant (ftamp's; harder than the thesis' Hanoi-2, see hanoi_2.yaml): four objects.
#
# Thesis (ch. 4, "Benchmarks"): Hanoi — the robots pick and place objects to solve a Tower of
# Hanoi with objects of EQUAL size and three tables; only the top object of a tower can be picked
# and at most one tower is allowed on each table; fewer objects than Blocks but longer plans.
# Three problems Hanoi-0..2 (no coordinates or plan lengths given in the thesis). Both arms are
# used (all ch. 4 domains have two 7-DOF arms), pick and place only (no handover).
#
# Built: the lab of the Blocks problems (Pandas Q, W at (-0.4, -0.3) and (0.4, -0.3), turned
# 90 deg, on the 2.3 x 1.24 m table, top z = 0.6), which is NOT placeable; three small tables
# 0.16 x 0.16 x 0.04 m (top z = 0.64): table_a (-0.8, -0.05) 0.47 m from Q / 1.23 m from W,
# table_b (0, 0.1) 0.57 m from both, table_c (0.8, -0.05) 1.23 m from Q / 0.47 m from W; equal
# cubes 0.06 m, the tower starts on table_a and must be rebuilt in the same order on table_c.
# Rules in our model: only clear blocks are picked (pick top_only; clear_Y), place targets are the
# three tables and the cubes (never the bare table), and `capacity: 1` on each table gives it a
# clear_ variable, so a table carries one tower. An arm holding a cube is a temporary buffer (a
# fourth "peg"); nothing is placed on a held cube.
# Reach (~0.75 m reliably): Q alone reaches table_a, W alone table_c, so every cube passes
# Q: a -> b, then W: b -> c (b reverses the order, c restores it): N = 4n actions for n cubes,
# and no shorter plan exists (no handover, so each cube needs an intermediate placement).
# The discrete model ignores reach: its optimal plans let W pick from table_a (or Q place on
# table_c) and use a held cube as buffer, so they are shorter and geometrically infeasible.
# N0: optimal, Fast Downward astar(hmax()) (astar(lmcut()) agrees).
#
# Tower A / B / C / D from table_a to table_c. N0 = 12 (W works on table_a while Q holds D).
# N = 16.
# Schema: see pick_place.yaml and the docstring of ftamp.scene.loader.
format: ftamp-problem/1
name: hanoi_split_2
description: >-
  Two Pandas, three tables, four equal cubes; move the tower A / B / C / D from table_a to
  table_c, one tower per table, top-only picks.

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
    placeable: false
    color: [0.8, 0.8, 0.8]
  - name: table_a
    size: [0.16, 0.16, 0.04]
    pose: {xyz: [-0.80, -0.05, 0.62]}
    color: [0.9, 0.1, 0.1]
  - name: table_b
    size: [0.16, 0.16, 0.04]
    pose: {xyz: [0.00, 0.10, 0.62]}
    color: [0.1, 0.9, 0.1]
  - name: table_c
    size: [0.16, 0.16, 0.04]
    pose: {xyz: [0.80, -0.05, 0.62]}
    color: [0.1, 0.1, 0.9]

objects:
  - name: A
    kind: block
    size: [0.06, 0.06, 0.06]
    init_parent: table_a
    init_pose: {at: [0.0, 0.0]}
    color: [0.9, 0.6, 0.1]
  - name: B
    kind: block
    size: [0.06, 0.06, 0.06]
    init_parent: A
    init_pose: {at: [0.0, 0.0]}
    color: [0.6, 0.2, 0.8]
  - name: C
    kind: block
    size: [0.06, 0.06, 0.06]
    init_parent: B
    init_pose: {at: [0.0, 0.0]}
    color: [0.2, 0.7, 0.7]
  - name: D
    kind: block
    size: [0.06, 0.06, 0.06]
    init_parent: C
    init_pose: {at: [0.0, 0.0]}
    color: [0.9, 0.9, 0.2]

goal:
  parents: {A: table_c, B: A, C: B, D: C}
  robots: {Q: free, W: free}

actions:
  pick: {top_only: true}
  place:
    targets: [table_a, table_b, table_c, A, B, C, D]   # never the bare table
    capacity: {table_a: 1, table_b: 1, table_c: 1}   # one tower per table

# The thesis' placement model (each object's centre over its direct support), declared so
# that the figures stay comparable; a new problem file defaults to placement: stable.
settings:
  placement: centre
