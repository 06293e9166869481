name: flip_boxes
task: flip_boxes
description: >
  Three open-top boxes lie upside down on the floor of a studio room; a toy hides under one
  of them (the seed picks which). Flip the boxes to find it.
room:
  size_m: [5.0, 4.0]
  layout: studio
  floor_rgb: [0.62, 0.52, 0.42]
  wall_rgb: [0.85, 0.83, 0.76]
robot:
  start: {x: 1.0, y: 2.0, yaw: 0.0}
  jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.08}
objects:
  - name: box_a
    category: box
    pose: {x: 2.9, y: 1.3}
    jitter: {x_m: 0.15, y_m: 0.08, yaw_rad: 0.5}
  - name: box_b
    category: box
    pose: {x: 3.0, y: 2.0}
    jitter: {x_m: 0.15, y_m: 0.08, yaw_rad: 0.5}
    rgb: [0.35, 0.60, 0.80]
  - name: box_c
    category: box
    pose: {x: 2.9, y: 2.7}
    jitter: {x_m: 0.15, y_m: 0.08, yaw_rad: 0.5}
    rgb: [0.55, 0.75, 0.35]
hidden:
  - name: toy
    category: toy
    inside: [box_a, box_b, box_c]
distractors:
  count: [1, 2]
  categories: [ball, cup, shoe]
