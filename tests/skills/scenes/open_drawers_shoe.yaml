name: open_drawers_shoe
task: open_drawers
description: >
  A two-drawer nightstand (0.45 x 0.40 x 0.55 m) at the end of a corridor, next to its
  south wall; a shoe lies where the robot's hind legs would stand to open it square on
  (a cup inside one drawer).
room:
  size_m: [5.0, 2.6]
  layout: corridor
robot:
  start: {x: 2.0, y: 1.3, yaw: 0.0}
  jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.08}
objects:
  - name: nightstand
    category: drawer_unit
    pose: {x: 4.75, y: 0.5, yaw: 3.14159}
    jitter: {y_m: 0.05}
    size_m: [0.45, 0.40, 0.55]
    drawers: 2
  - name: shoe
    category: shoe
    pose: {x: 3.3, y: 0.6, yaw: 2.3}
    jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 1.0}
hidden:
  - name: cup
    category: cup
    inside: nightstand
