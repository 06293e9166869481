name: open_drawers_low
task: open_drawers
description: A low single-drawer box (0.5 x 0.4 x 0.35 m, handle at 0.19 m) facing north; a toy inside.
room:
  size_m: [4.0, 4.0]
  layout: small_square
robot:
  start: {x: 2.0, y: 2.4, yaw: -1.5708}
  jitter: {x_m: 0.2, y_m: 0.1, yaw_rad: 0.1}
objects:
  - name: low_box
    category: drawer_unit
    pose: {x: 2.0, y: 0.3, yaw: 1.5708}
    jitter: {x_m: 0.4, yaw_rad: 0.3}
    size_m: [0.5, 0.4, 0.35]
    drawers: 1
hidden:
  - name: toy
    category: toy
    inside: low_box
