name: open_drawers_wide
task: open_drawers
description: A wide, deep dresser (1.2 x 0.7 x 0.9 m, four drawers, 0.53 m of travel) at an oblique yaw; a shoe and a ball in two of its drawers.
room:
  size_m: [5.0, 5.0]
  layout: open_room
robot:
  start: {x: 1.6, y: 1.6, yaw: 0.8}
  jitter: {x_m: 0.15, y_m: 0.15, yaw_rad: 0.1}
objects:
  - name: dresser
    category: drawer_unit
    pose: {x: 3.6, y: 3.5, yaw: -2.3}
    jitter: {x_m: 0.2, y_m: 0.2, yaw_rad: 0.4}
    size_m: [1.2, 0.7, 0.9]
    drawers: 4
hidden:
  - name: shoe
    category: shoe
    inside: dresser/drawer_1
  - name: ball
    category: ball
    inside: dresser/drawer_3
