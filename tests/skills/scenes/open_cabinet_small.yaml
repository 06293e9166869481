name: open_cabinet_small
task: custom
description: A small, low cabinet (0.35 x 0.35 x 0.45 m) facing west, turned up to 0.3 rad; a cup inside. Its handle sits at 0.22 m.
room:
  size_m: [4.0, 4.0]
  layout: small_square
robot:
  start: {x: 1.5, y: 2.0, yaw: 0.0}
  jitter: {x_m: 0.15, y_m: 0.15, yaw_rad: 0.1}
objects:
  - name: cabinet
    category: cabinet
    pose: {x: 3.6, y: 2.0, yaw: 3.14159}
    jitter: {y_m: 0.3, yaw_rad: 0.3}
    size_m: [0.35, 0.35, 0.45]
hidden:
  - name: cup
    category: cup
    inside: cabinet
