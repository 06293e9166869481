name: grasp_boxes_tight
task: flip_boxes
description: >
  A small room with boxes against the walls, in a corner and close together, turned any
  way; a toy hides under one of them. Checks that flip finds a side to stand at and a
  side to turn the box onto where the walls and the other boxes leave room.
room:
  size_m: [4.2, 3.6]
  layout: tight
robot:
  start: {x: 0.9, y: 1.8, yaw: 0.0}
  jitter: {x_m: 0.1, y_m: 0.15, yaw_rad: 0.2}
objects:
  - name: corner_box
    category: box
    pose: {x: 3.8, y: 0.4}
    jitter: {x_m: 0.05, y_m: 0.05, yaw_rad: 0.6}
  - name: wall_box
    category: box
    pose: {x: 3.85, y: 1.9}
    size_m: [0.36, 0.3, 0.25]
    jitter: {x_m: 0.03, y_m: 0.2, yaw_rad: 0.4}
    rgb: [0.35, 0.60, 0.80]
  - name: pair_box_a
    category: box
    pose: {x: 2.4, y: 2.95}
    jitter: {x_m: 0.1, y_m: 0.05, yaw_rad: 3.14159}
    rgb: [0.55, 0.75, 0.35]
  - name: pair_box_b
    category: box
    pose: {x: 2.95, y: 2.95}
    size_m: [0.28, 0.28, 0.2]
    jitter: {x_m: 0.05, y_m: 0.05, yaw_rad: 3.14159}
    rgb: [0.75, 0.45, 0.60]
hidden:
  - name: toy
    category: toy
    inside: [corner_box, wall_box, pair_box_a, pair_box_b]
distractors:
  count: [0, 1]
  categories: [ball, cup]
