name: grasp_collect_under_caged
task: household
description: >
  A toy caged under a coffee table whose apron (0.31 m) leaves a 0.10 m gap, lower than the
  toy: collect must refuse it cleanly (unreachable, naming the gap) and the goal run stop
  saying why.
room:
  size_m: [5.0, 4.5]
  layout: corner
  walls: [north, east]
robot:
  start: {x: 1.6, y: 1.0, yaw: 0.72}
  jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.06}
objects:
  - name: coffee_table
    category: table
    pose: {x: 2.2, y: 2.85}
    jitter: {x_m: 0.1, y_m: 0.05}
    size_m: [1.0, 0.7, 0.45]
    skirt_m: 0.31
  - name: blanket
    category: blanket
    pose: {x: 0.9, y: 3.4}
hidden:
  - name: toy
    category: toy
    under: coffee_table
