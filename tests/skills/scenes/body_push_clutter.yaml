name: body_push_clutter
task: push_boxes
description: >
  A carton between a cabinet and a sofa, seen at an angle; a chair in a corner by a
  partition. A cup hides behind the carton, a toy behind the chair.
room:
  size_m: [5.0, 4.5]
  layout: clutter
  partitions:
    - {start: [3.6, 3.2], end: [5.0, 3.2]}
robot:
  start: {x: 1.0, y: 1.0, yaw: 0.6}
  jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.1}
objects:
  - name: cabinet
    category: cabinet
    pose: {x: 2.9, y: 0.45, yaw: 1.5708}
  - name: carton
    category: large_box
    pose: {x: 2.75, y: 1.55}
    jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.6}
    size_m: [0.55, 0.45, 0.6]
  - name: sofa
    category: sofa
    pose: {x: 1.6, y: 3.9, yaw: -1.5708}
  - name: chair
    category: chair
    pose: {x: 3.2, y: 2.6, yaw: 2.4}
    jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.6}
    size_m: [0.5, 0.5, 0.9]
    mass_kg: 7.0
hidden:
  - name: cup
    category: cup
    behind: carton
  - name: toy
    category: toy
    behind: chair
distractors:
  count: [0, 2]
  categories: [ball, shoe]
