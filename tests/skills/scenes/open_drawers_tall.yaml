name: open_drawers_tall
task: open_drawers
description: A tall chest of five drawers (0.6 x 0.45 x 1.1 m) facing west; a cup in the top drawer (handle at 0.98 m), a book in the bottom one, a toy in the middle one.
room:
  size_m: [4.5, 3.5]
  layout: corridor
robot:
  start: {x: 1.6, y: 1.75, yaw: 0.0}
  jitter: {x_m: 0.15, y_m: 0.15, yaw_rad: 0.1}
objects:
  - name: chest
    category: drawer_unit
    pose: {x: 4.2, y: 1.75, yaw: 3.14159}
    jitter: {y_m: 0.3, yaw_rad: 0.2}
    size_m: [0.6, 0.45, 1.1]
    drawers: 5
hidden:
  - name: cup
    category: cup
    inside: chest/drawer_4
  - name: book
    category: book
    inside: chest/drawer_0
  - name: toy
    category: toy
    inside: chest/drawer_2
