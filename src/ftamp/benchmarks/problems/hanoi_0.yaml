# Hanoi-0 (thesis ch. 4; MBTS-0 10.4 s, N1-eager 7.0 s): two objects.
#
# Thesis (ch. 4, "Benchmarks"): Hanoi — the robots pick and place objects to solve a Tower of
# Hanoi with objects of EQUAL size and three tables; only the top object of a tower can be picked
# and at most one tower is allowed on each table; fewer objects than Blocks but longer plans.
# Three problems Hanoi-0..2 (no coordinates or plan lengths given in the thesis). Both arms are
# used (all ch. 4 domains have two 7-DOF arms), pick and place only (no handover).
#
# Built: the lab of the Blocks problems (Pandas Q, W at (-0.4, -0.3) and (0.4, -0.3), turned
# 90 deg, on the 2.3 x 1.24 m table, top z = 0.6), which is NOT placeable; three small tables
# 0.16 x 0.16 x 0.04 m (top z = 0.64) between the arms, where both reach (see blocks_0.yaml):
# table_a (-0.22, 0), table_b (0, 0.2), table_c (0.22, 0), 0.69 m or less from each base;
# equal cubes 0.06 m, the tower starts on table_a and must be rebuilt in the same order on
# table_c.
# Rules in our model: only clear blocks are picked (pick top_only; clear_Y), place targets are the
# three tables and the cubes (never the bare table), and `capacity: 1` on each table gives it a
# clear_ variable, so a table carries one tower. An arm holding a cube is a temporary buffer (a
# fourth "peg"); nothing is placed on a held cube.
# Why shared: the thesis' N=4 meta needs 2.9 and 3.4 Keyframes-NLP calls per run on Hanoi-0 and
# Hanoi-1 (MBTS-0: 4 and 6), a few refuted plans; with table_a reached by Q alone and table_c by
# W alone (hanoi_split_k) every optimal discrete plan is infeasible.
# N0: optimal, Fast Downward astar(hmax()) (astar(lmcut()) agrees).
#
# Tower A / B (B on top) from table_a to table_c. N0 = 4; N = 4 (both arms reach every table).
# Schema: see pick_place.yaml and the docstring of ftamp.scene.loader.
format: ftamp-problem/1
name: hanoi_0
description: >-
  Two Pandas, three tables, two equal cubes; move the tower A / B from table_a to table_c,
  one tower per table, top-only picks.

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
    pose: {xyz: [-0.22, 0.00, 0.62]}
    color: [0.9, 0.1, 0.1]
  - name: table_b
    size: [0.16, 0.16, 0.04]
    pose: {xyz: [0.00, 0.20, 0.62]}
    color: [0.1, 0.9, 0.1]
  - name: table_c
    size: [0.16, 0.16, 0.04]
    pose: {xyz: [0.22, 0.00, 0.62]}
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

goal:
  parents: {A: table_c, B: A}
  robots: {Q: free, W: free}

actions:
  pick: {top_only: true}
  place:
    targets: [table_a, table_b, table_c, A, B]   # never the bare table
    capacity: {table_a: 1, table_b: 1, table_c: 1}   # one tower per table

# The thesis' placement model (each object's centre over its direct support), declared so
# that the figures stay comparable; a new problem file defaults to placement: stable.
settings:
  placement: centre
