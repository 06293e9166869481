name: open_cabinet_chair
task: custom
description: >
  A cabinet (0.6 x 0.45 x 0.8 m) against the east wall with a chair standing where the
  robot must stand to open it and a bookshelf beside it; a cup inside.
room:
  size_m: [5.0, 4.5]
  layout: corner
  walls: [north, east]
robot:
  start: {x: 1.4, y: 1.2, yaw: 0.5}
  jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.06}
objects:
  - name: cabinet
    category: cabinet
    pose: {x: 4.7, y: 2.0, yaw: 3.14159}
    jitter: {y_m: 0.1}
  - name: shelf
    category: shelf
    pose: {x: 4.78, y: 3.6, yaw: 3.14159}
  - name: chair
    category: chair
    pose: {x: 3.55, y: 1.75, yaw: 2.8}
    jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.3}
hidden:
  - name: cup
    category: cup
    inside: cabinet
distractors:
  count: [0, 1]
  categories: [ball, shoe]
