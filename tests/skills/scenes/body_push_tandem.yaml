name: body_push_tandem
task: push_boxes
description: >
  Two obstructions one behind the other along the robot's line of sight: a low wide
  carton in front, a chair behind it, near the south wall. A cup hides between them
  (behind the carton) and a toy behind the chair. The carton must go north (the wall is
  0.5 m south of it) and the chair is seen only over the carton at first.
room:
  size_m: [5.0, 4.5]
  layout: tandem
robot:
  start: {x: 0.8, y: 1.2, yaw: 0.0}
  jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.1}
objects:
  - name: carton
    category: large_box
    pose: {x: 2.3, y: 1.0}
    jitter: {x_m: 0.1, y_m: 0.05, yaw_rad: 0.3}
    size_m: [0.5, 0.8, 0.4]
    mass_kg: 4.0
  - name: chair
    category: chair
    pose: {x: 3.4, y: 1.1, yaw: 3.14159}
    jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.5}
hidden:
  - name: cup
    category: cup
    behind: carton
  - name: toy
    category: toy
    behind: chair
distractors:
  count: [0, 1]
  categories: [ball, shoe]
