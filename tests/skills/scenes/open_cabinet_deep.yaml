name: open_cabinet_deep
task: custom
description: A deep, squat cabinet (0.7 x 0.7 x 0.6 m) facing east from the west wall; a ball inside.
room:
  size_m: [4.5, 4.0]
  layout: small_square
robot:
  start: {x: 2.8, y: 2.0, yaw: 3.14159}
  jitter: {x_m: 0.15, y_m: 0.2, yaw_rad: 0.1}
objects:
  - name: sideboard
    category: cabinet
    pose: {x: 0.55, y: 2.0, yaw: 0.0}
    jitter: {y_m: 0.4, yaw_rad: 0.2}
    size_m: [0.7, 0.7, 0.6]
hidden:
  - name: ball
    category: ball
    inside: sideboard
