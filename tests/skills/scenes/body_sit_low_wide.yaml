name: body_sit_low_wide
task: check_underneath
description: >
  A low, long bench-table (2.2 x 0.6 x 0.4 m) against the north wall with a deep apron
  (0.14 m gap); a ball and a toy lie under it side by side.
room:
  size_m: [4.5, 3.5]
  layout: bench
robot:
  start: {x: 1.2, y: 1.0, yaw: 0.9}
  jitter: {x_m: 0.15, y_m: 0.1, yaw_rad: 0.1}
objects:
  - name: bench
    category: table
    pose: {x: 2.4, y: 3.05, yaw: 1.5708}
    jitter: {x_m: 0.15, y_m: 0.05, yaw_rad: 0.05}
    size_m: [2.2, 0.6, 0.4]
    skirt_m: 0.22
hidden:
  - name: ball
    category: ball
    under: bench
  - name: toy
    category: toy
    under: bench
