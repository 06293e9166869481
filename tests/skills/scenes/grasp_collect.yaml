name: grasp_collect
task: custom
description: >
  Small things lying about on the floor of a room, turned any way (a toy, a cup, a ball,
  a shoe, a bottle), a chair and a blanket that is not square to the walls. Checks that
  collect picks each kind up and puts it down inside the blanket's footprint.
room:
  size_m: [6.0, 5.0]
  layout: playroom
robot:
  start: {x: 1.2, y: 2.5, yaw: 0.0}
  jitter: {x_m: 0.15, y_m: 0.2, yaw_rad: 0.3}
objects:
  - name: toy
    category: toy
    pose: {x: 3.0, y: 1.4}
    jitter: {x_m: 0.3, y_m: 0.3, yaw_rad: 3.14159}
  - name: cup
    category: cup
    pose: {x: 3.4, y: 2.6}
    jitter: {x_m: 0.3, y_m: 0.3, yaw_rad: 3.14159}
  - name: ball
    category: ball
    pose: {x: 2.6, y: 3.6}
    jitter: {x_m: 0.3, y_m: 0.3}
  - name: shoe
    category: shoe
    pose: {x: 4.4, y: 1.6}
    jitter: {x_m: 0.3, y_m: 0.3, yaw_rad: 3.14159}
  - name: bottle
    category: bottle
    pose: {x: 4.2, y: 3.4}
    jitter: {x_m: 0.3, y_m: 0.3, yaw_rad: 3.14159}
  - name: chair
    category: chair
    pose: {x: 5.3, y: 2.5, yaw: 3.14159}
    jitter: {x_m: 0.1, y_m: 0.3, yaw_rad: 0.5}
  - name: blanket
    category: blanket
    pose: {x: 1.4, y: 4.2}
    jitter: {x_m: 0.2, y_m: 0.1, yaw_rad: 0.6}
