name: open_cabinet_broad
task: custom
description: A broad, low sideboard with one 1.4 m door (1.4 x 0.5 x 0.7 m) facing south from the north wall; a shoe inside. The door swings a 1.4 m leaf, so the base must follow it round the hinge.
room:
  size_m: [6.0, 5.0]
  layout: wide_room
robot:
  start: {x: 3.0, y: 2.2, yaw: 1.5708}
  jitter: {x_m: 0.15, y_m: 0.1, yaw_rad: 0.1}
objects:
  - name: sideboard
    category: cabinet
    pose: {x: 3.0, y: 4.65, yaw: -1.5708}
    jitter: {x_m: 0.3, yaw_rad: 0.1}
    size_m: [1.4, 0.5, 0.7]
hidden:
  - name: shoe
    category: shoe
    inside: sideboard
