name: open_cabinet_oblique
task: custom
description: A narrow cabinet (0.4 x 0.4 x 1.0 m) standing free in the room at an oblique yaw (-2.4 +- 0.5 rad); a bottle inside.
room:
  size_m: [5.0, 5.0]
  layout: open_room
robot:
  start: {x: 1.2, y: 1.4, yaw: 0.6}
  jitter: {x_m: 0.15, y_m: 0.15, yaw_rad: 0.1}
objects:
  - name: locker
    category: cabinet
    pose: {x: 3.3, y: 3.0, yaw: -2.4}
    jitter: {x_m: 0.2, y_m: 0.2, yaw_rad: 0.5}
    size_m: [0.4, 0.4, 1.0]
hidden:
  - name: bottle
    category: bottle
    inside: locker
distractors:
  count: [0, 2]
  categories: [ball, shoe]
