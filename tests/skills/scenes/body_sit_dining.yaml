name: body_sit_dining
task: check_underneath
description: >
  A tall dining table (1.6 x 0.9 x 0.75 m, 0.12 m apron) with two chairs pushed in on
  one long side; a toy lies under it. Yaw jitter on the table.
room:
  size_m: [5.0, 4.5]
  layout: dining
robot:
  start: {x: 0.9, y: 2.2, yaw: 0.0}
  jitter: {x_m: 0.1, y_m: 0.15, yaw_rad: 0.1}
objects:
  - name: table
    category: table
    pose: {x: 3.0, y: 2.3, yaw: 0.0}
    jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.25}
    size_m: [1.6, 0.9, 0.75]
    skirt_m: 0.12
  - name: chair_a
    category: chair
    pose: {x: 4.1, y: 1.9, yaw: 3.14159}
    jitter: {yaw_rad: 0.2}
  - name: chair_b
    category: chair
    pose: {x: 4.1, y: 2.75, yaw: 3.14159}
    jitter: {yaw_rad: 0.2}
hidden:
  - name: toy
    category: toy
    under: table
