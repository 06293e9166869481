name: body_push_wall
task: push_boxes
description: >
  A carton stands close to the north wall and a chair near a shelf: each can be pushed
  only one way (away from the wall, away from the shelf). A shoe hides behind the carton,
  a toy behind the chair. Full yaw jitter on both.
room:
  size_m: [5.0, 4.0]
  layout: wall_side
robot:
  start: {x: 0.9, y: 2.0, yaw: 0.0}
  jitter: {x_m: 0.15, y_m: 0.15, yaw_rad: 0.1}
objects:
  - name: carton
    category: large_box
    pose: {x: 2.9, y: 3.35}
    jitter: {x_m: 0.1, y_m: 0.05, yaw_rad: 0.4}
  - name: shelf
    category: shelf
    pose: {x: 3.0, y: 0.75, yaw: 1.5708}
    size_m: [1.0, 0.35, 1.2]
  - name: chair
    category: chair
    pose: {x: 3.0, y: 1.65}
    jitter: {x_m: 0.1, y_m: 0.05, yaw_rad: 3.14159}
hidden:
  - name: shoe
    category: shoe
    behind: carton
  - name: toy
    category: toy
    behind: chair
