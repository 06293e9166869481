name: grasp_collect_corner
task: custom
description: >
  Small things against the walls, beside a sofa and on a low table, and a small blanket
  in a corner. Checks that collect reaches things near furniture and walls and finds room
  on a small blanket.
room:
  size_m: [5.0, 4.5]
  layout: living_corner
robot:
  start: {x: 2.5, y: 1.0, yaw: 1.57}
  jitter: {x_m: 0.2, y_m: 0.15, yaw_rad: 0.3}
objects:
  - name: sofa
    category: sofa
    pose: {x: 2.6, y: 4.0, yaw: -1.5708}
  - name: low_table
    category: table
    pose: {x: 3.9, y: 2.2}
    size_m: [0.8, 0.6, 0.42]
  - name: cup
    category: cup
    pose: {x: 3.85, y: 2.15, yaw: 0.4}
    on_top_of: low_table
    jitter: {x_m: 0.1, y_m: 0.15, yaw_rad: 3.14159}
  - name: toy
    category: toy
    pose: {x: 1.4, y: 2.4}
    jitter: {x_m: 0.3, y_m: 0.3, yaw_rad: 3.14159}
  - name: ball
    category: ball
    pose: {x: 2.6, y: 2.5}
    jitter: {x_m: 0.3, y_m: 0.2}
  - name: shoe
    category: shoe
    pose: {x: 4.75, y: 0.7, yaw: 1.57}
    jitter: {x_m: 0.03, y_m: 0.2, yaw_rad: 0.4}
  - name: bottle
    category: bottle
    pose: {x: 1.5, y: 3.35}
    jitter: {x_m: 0.2, y_m: 0.03, yaw_rad: 3.14159}
  - name: blanket
    category: blanket
    pose: {x: 0.4, y: 0.4}
    size_m: [0.6, 0.5, 0.02]
    jitter: {yaw_rad: 0.3}
