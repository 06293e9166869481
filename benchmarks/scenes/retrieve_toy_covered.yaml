name: retrieve_toy_covered
task: household
description: >
  A living-room corner for the retrieval goal (`--goal "collect toy"`) where the toy can be
  taken: it hides under a cloth (a ball inside an upside-down crate), beside a sofa and a
  chair, with a blanket by the wall. The goal planner explores until the toy is seen, walks
  the graph from it to the root, and carries it onto the blanket.
  (The built-in household scene's toy is caged under its coffee table: see docs/skills.md.)
room:
  size_m: [5.5, 4.5]
  layout: corner
  walls: [north, east]
robot:
  start: {x: 1.2, y: 1.2, yaw: 0.6}
  jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.1}
objects:
  - name: sofa
    category: sofa
    pose: {x: 2.4, y: 4.0, yaw: -1.5708}
  - name: chair
    category: chair
    pose: {x: 4.6, y: 0.9, yaw: 2.5}
  - name: cloth
    category: cloth
    pose: {x: 3.0, y: 2.2}
    jitter: {x_m: 0.15, y_m: 0.15, yaw_rad: 1.0}
  - name: crate
    category: box
    pose: {x: 3.9, y: 3.0}
    jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.8}
  - name: blanket
    category: blanket
    pose: {x: 1.1, y: 2.9}
    jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.3}
hidden:
  - name: toy
    category: toy
    under: cloth
  - name: ball
    category: ball
    inside: crate
distractors:
  count: [0, 2]
  categories: [ball, shoe, cup]
