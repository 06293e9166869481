name: grasp_collect_under_wide
task: household
description: >
  A larger coffee table (1.4 x 0.75 m, a 0.19 m apron: a 0.22 m gap) with a toy and a ball
  under it side by side, so the toy lies off the table's middle along its length, turned
  any way; a sofa on one long side, so the robot reaches in from the other.
room:
  size_m: [5.5, 4.5]
  layout: corner
  walls: [north, east]
robot:
  start: {x: 1.2, y: 1.0, yaw: 0.6}
  jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.1}
objects:
  - name: sofa
    category: sofa
    pose: {x: 2.8, y: 4.0, yaw: -1.5708}
  - name: coffee_table
    category: table
    pose: {x: 2.8, y: 2.75, yaw: 1.5708}
    jitter: {x_m: 0.15, y_m: 0.05, yaw_rad: 0.05}
    size_m: [1.4, 0.75, 0.45]
    skirt_m: 0.19
  - name: blanket
    category: blanket
    pose: {x: 0.9, y: 3.2}
hidden:
  - name: ball
    category: ball
    under: coffee_table
  - name: toy
    category: toy
    under: coffee_table
