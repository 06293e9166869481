name: open_drawers_tower
task: open_drawers
description: A tall, narrow tower of four drawers (0.5 x 0.45 x 1.3 m; the top handle at 1.13 m) facing north; a cup in the top drawer, a ball in the second.
room:
  size_m: [4.5, 4.5]
  layout: small_square
robot:
  start: {x: 2.2, y: 3.3, yaw: -1.5708}
  jitter: {x_m: 0.15, y_m: 0.1, yaw_rad: 0.1}
objects:
  - name: tower
    category: drawer_unit
    pose: {x: 2.2, y: 0.35, yaw: 1.5708}
    jitter: {x_m: 0.4, yaw_rad: 0.15}
    size_m: [0.5, 0.45, 1.3]
    drawers: 4
hidden:
  - name: cup
    category: cup
    inside: tower/drawer_3
  - name: ball
    category: ball
    inside: tower/drawer_1
