name: open_drawers_pair
task: open_drawers
description: A narrow nightstand (0.4 x 0.35 x 0.5 m, two drawers) facing east and a cabinet beside it facing east too; a cup in one nightstand drawer, a book in the cabinet.
room:
  size_m: [4.5, 4.0]
  layout: bedroom
robot:
  start: {x: 2.8, y: 1.8, yaw: 3.14159}
  jitter: {x_m: 0.15, y_m: 0.15, yaw_rad: 0.1}
objects:
  - name: nightstand
    category: drawer_unit
    pose: {x: 0.3, y: 1.2, yaw: 0.0}
    jitter: {y_m: 0.1, yaw_rad: 0.2}
    size_m: [0.4, 0.35, 0.5]
    drawers: 2
  - name: cupboard
    category: cabinet
    pose: {x: 0.35, y: 2.5, yaw: 0.0}
    jitter: {y_m: 0.1, yaw_rad: 0.2}
hidden:
  - name: cup
    category: cup
    inside: nightstand
  - name: book
    category: book
    inside: cupboard
