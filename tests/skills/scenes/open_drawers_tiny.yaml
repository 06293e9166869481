name: open_drawers_tiny
task: open_drawers
description: A tiny one-drawer box on the floor (0.3 x 0.3 x 0.23 m; its handle at 0.12 m) facing west; a cup inside.
room:
  size_m: [4.0, 3.5]
  layout: small_square
robot:
  start: {x: 1.5, y: 1.75, yaw: 0.0}
  jitter: {x_m: 0.15, y_m: 0.15, yaw_rad: 0.1}
objects:
  - name: box_drawer
    category: drawer_unit
    pose: {x: 3.7, y: 1.75, yaw: 3.14159}
    jitter: {y_m: 0.4, yaw_rad: 0.3}
    size_m: [0.3, 0.3, 0.23]
    drawers: 1
hidden:
  - name: cup
    category: cup
    inside: box_drawer
