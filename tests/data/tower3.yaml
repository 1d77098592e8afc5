# three 5 cm blocks to stack on a small pad with one Panda (the stability tests)
format: ftamp-problem/1
name: tower3
robots:
  - {name: Q, kind: panda, base: {xyz: [0.0, -0.3, 0.6], yaw_deg: 90}}
surfaces:
  - {name: table, size: [1.6, 1.2, 0.1], pose: {xyz: [0.0, 0.0, 0.55]}}
  - {name: pad, size: [0.08, 0.08, 0.02], pose: {xyz: [0.0, 0.2, 0.61]}}
objects:
  - {name: A, kind: block, size: [0.05, 0.05, 0.05], init_parent: table, init_pose: {at: [-0.25, 0.1]}}
  - {name: B, kind: block, size: [0.05, 0.05, 0.05], init_parent: table, init_pose: {at: [0.25, 0.1]}}
  - {name: C, kind: block, size: [0.05, 0.05, 0.05], init_parent: table, init_pose: {at: [0.3, 0.3]}}
goal:
  parents: {A: pad, B: A, C: B}
