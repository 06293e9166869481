name: cabinet_corner
task: custom
description: A small square room with one cabinet against the far wall; a bottle waits inside.
room:
  size_m: [4.0, 3.5]
  layout: small_square
  floor_rgb: [0.60, 0.50, 0.40]
robot:
  start: {x: 1.0, y: 1.75, yaw: 0.0}
  jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.1}
objects:
  - name: cabinet
    category: cabinet
    pose: {x: 3.7, y: 1.75, yaw: 3.14159}
    jitter: {y_m: 0.3}
hidden:
  - name: bottle
    category: bottle
    inside: cabinet
distractors:
  count: [0, 1]
  categories: [ball, toy]
