# Banana scenario, instance 5 of 8 (thesis ch. 6, "Scenarios": Banana, fig. keyframes-banana,
# banana-with-regrasp and instances-banana). What follows the thesis: one 8-DOF robot that uses
# both ends of its kinematic chain (it stands on one end and acts with the other), grasps by
# touch; the banana hangs out of its reach from the floor: it moves the light-brown box under
# the banana, climbs onto the box, takes the banana and puts it on the red goal; a dark-brown
# obstacle constrains where the box can go. The 8 instances differ in obstacle, box, banana and
# goal placement.
# What this file chooses (the thesis gives no coordinates): the built-in two-ended `climber`
# (8 joints, 1.78 m long straight; ends foot_a, foot_b), standing on foot_a at the origin of a
# 4 x 4 m floor; a 30 cm box 0.9-1.25 m away, so far from the banana that standing on it where it
# starts does not reach it (the robot must move it); the banana (5 x 20 x 5 cm) hangs under a hook with its
# underside 1.85 m over the floor (out of reach from the floor: the robot is 1.78 m long) and
# 1.55 m over the box top; the goal pad on a 1.2 m stand.
format: ftamp-problem/1
name: sample_banana_5
description: >-
  Banana (sampling), instance 5: two posts flank the banana's hanging point: the box fits between them.

robots:
  - name: W
    kind: two_ended              # the built-in climber (no urdf: ends foot_a, foot_b)
    anchor_end: foot_a
    base: {xyz: [0.0, 0.0, 0.0]} # foot_a's frame at the start, on the floor
    q_init: [0, 0, 0, 0, 0, 0, 0, 0]

surfaces:
  - name: floor
    size: [4.0, 4.0, 0.1]
    pose: {xyz: [0.0, 0.0, -0.05]}
    color: [0.85, 0.85, 0.85]
  - name: hook
    size: [0.1, 0.1, 0.04]
    pose: {xyz: [0.55, 0.45, 1.92]}
    placeable: false
    color: [0.3, 0.3, 0.3]
  - name: stand
    size: [0.3, 0.3, 1.2]
    pose: {xyz: [-0.35, 0.75, 0.6]}
    color: [1.0, 0.0, 0.0]

obstacles:
  - name: post
    size: [0.2, 0.2, 0.6]
    pose: {xyz: [0.95, 0.45, 0.3]}
    color: [0.4, 0.26, 0.13]
  - name: post2
    size: [0.2, 0.2, 0.6]
    pose: {xyz: [0.15, 0.45, 0.3]}
    color: [0.4, 0.26, 0.13]

objects:
  - name: box
    kind: block
    size: [0.3, 0.3, 0.3]
    init_parent: floor
    init_pose: {at: [0.8, -0.95]}
    color: [0.8, 0.65, 0.45]
  - name: banana
    kind: block
    size: [0.05, 0.2, 0.05]
    init_parent: hook            # hangs under it: centre 6.5 cm below the hook's top face
    init_pose: {xyz: [0.0, 0.0, -0.065]}
    color: [1.0, 0.9, 0.1]

goal:
  parents: {banana: stand}

actions:
  pick: {robots: [W]}
  place: {robots: [W], targets: [floor, stand]}
  climb: {robots: [W], targets: [box]}

# the sampler's default plan (top-level `plan`, docs/problem_format.md)
plan: [pick box W box_init, place box W floor, climb W foot_b W_init box,
       pick banana W banana_init, place banana W stand]

settings:
  placement: centre
  grasps: {box: [touch], banana: [touch]}
  sampling_evaluations: 2000   # an 8-joint chain needs more than the default 600
  sampling_init: center        # near its initial configuration: random 8-joint starts tangle
