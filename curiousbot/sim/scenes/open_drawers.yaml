name: open_drawers
task: open_drawers
description: >
  A dresser and a nightstand stand at the end of a corridor; a cup hides in one of their
  drawers and a book in a dresser drawer. Open the drawers to find them.
room:
  size_m: [6.0, 2.6]
  layout: corridor
  floor_rgb: [0.50, 0.42, 0.36]
  wall_rgb: [0.78, 0.82, 0.84]
robot:
  start: {x: 3.4, y: 1.3, yaw: 0.0}
  jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.08}
objects:
  - name: dresser
    category: drawer_unit
    pose: {x: 5.7, y: 1.45, yaw: 3.14159}
    jitter: {y_m: 0.1}
    drawers: 3
  - name: nightstand
    category: drawer_unit
    pose: {x: 5.75, y: 0.5, yaw: 3.14159}
    size_m: [0.45, 0.40, 0.55]
    drawers: 2
    rgb: [0.60, 0.42, 0.30]
hidden:
  - name: cup
    category: cup
    inside: [dresser, nightstand]
  - name: book
    category: book
    inside: dresser
distractors:
  count: [0, 1]
  categories: [ball, shoe]
