name: open_cabinet_tiny
task: custom
description: A tiny floor cabinet (0.3 x 0.3 x 0.3 m; its handle at 0.15 m, 9 cm long) facing east, turned up to 0.4 rad; a cup inside.
room:
  size_m: [4.0, 4.0]
  layout: small_square
robot:
  start: {x: 2.4, y: 2.0, yaw: 3.14159}
  jitter: {x_m: 0.15, y_m: 0.15, yaw_rad: 0.1}
objects:
  - name: cubby
    category: cabinet
    pose: {x: 0.4, y: 2.0, yaw: 0.0}
    jitter: {y_m: 0.4, yaw_rad: 0.4}
    size_m: [0.3, 0.3, 0.3]
hidden:
  - name: cup
    category: cup
    inside: cubby
