name: grasp_box_sizes
task: flip_boxes
description: >
  Four upside-down boxes of very different sizes (small, large and heavier, tall, flat
  and wide), turned any way; a toy hides under one of them. Checks that flip derives the
  edge, the lift and the turn from each box's own geometry.
room:
  size_m: [6.0, 5.0]
  layout: studio
robot:
  start: {x: 1.2, y: 2.5, yaw: 0.0}
  jitter: {x_m: 0.15, y_m: 0.15, yaw_rad: 0.2}
objects:
  - name: small_box
    category: box
    pose: {x: 3.2, y: 1.0}
    size_m: [0.2, 0.2, 0.15]
    mass_kg: 0.3
    jitter: {x_m: 0.15, y_m: 0.1, yaw_rad: 3.14159}
  - name: large_box
    category: box
    pose: {x: 3.4, y: 2.0}
    size_m: [0.5, 0.42, 0.36]
    mass_kg: 1.2
    jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 3.14159}
    rgb: [0.35, 0.60, 0.80]
  - name: tall_box
    category: box
    pose: {x: 3.2, y: 3.1}
    size_m: [0.26, 0.24, 0.42]
    jitter: {x_m: 0.15, y_m: 0.1, yaw_rad: 3.14159}
    rgb: [0.55, 0.75, 0.35]
  - name: flat_box
    category: box
    pose: {x: 4.6, y: 2.6}
    size_m: [0.48, 0.46, 0.15]
    jitter: {x_m: 0.15, y_m: 0.15, yaw_rad: 3.14159}
    rgb: [0.75, 0.45, 0.60]
hidden:
  - name: toy
    category: toy
    inside: [small_box, large_box, tall_box, flat_box]
distractors:
  count: [0, 2]
  categories: [ball, cup, shoe]
