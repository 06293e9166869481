name: lift_cloth
task: lift_cloth
description: >
  Two cloths lie crumpled on the floor of a wide hall; a toy hides under one of them. Lift
  the cloths to see under; a blanket waits for collected things.
room:
  size_m: [7.0, 5.0]
  layout: wide_hall
  floor_rgb: [0.66, 0.60, 0.50]
  wall_rgb: [0.80, 0.84, 0.78]
robot:
  start: {x: 1.5, y: 2.5, yaw: 0.0}
  jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.08}
objects:
  - name: cloth_a
    category: cloth
    pose: {x: 3.3, y: 1.95}
    jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.3}
  - name: cloth_b
    category: cloth
    pose: {x: 3.4, y: 3.1}
    jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.3}
    rgb: [0.75, 0.30, 0.55]
  - name: blanket
    category: blanket
    pose: {x: 2.6, y: 4.2}
hidden:
  - name: toy
    category: toy
    under: [cloth_a, cloth_b]
distractors:
  count: [0, 2]
  categories: [ball, cup, book]
