name: grasp_collect_under_dining
task: household
description: >
  A toy under a dining table 0.72 m high without an apron (the gap is the top's underside,
  0.68 m), a chair by it and a blanket: collect reaches under the table's edge sitting.
room:
  size_m: [5.0, 4.5]
  layout: corner
  walls: [north, east]
robot:
  start: {x: 1.0, y: 1.0, yaw: 0.7}
  jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.1}
objects:
  - name: dining_table
    category: table
    pose: {x: 2.8, y: 2.6, yaw: 0.3}
    jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.3}
    size_m: [1.2, 0.8, 0.72]
  - name: chair
    category: chair
    pose: {x: 4.2, y: 2.4, yaw: 3.14}
  - name: blanket
    category: blanket
    pose: {x: 1.0, y: 3.5}
hidden:
  - name: toy
    category: toy
    under: dining_table
