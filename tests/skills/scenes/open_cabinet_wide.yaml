name: open_cabinet_wide
task: custom
description: A wide, tall wardrobe-like cabinet (1.0 x 0.5 x 1.4 m, one door) facing north against the south wall; a toy inside.
room:
  size_m: [5.0, 4.5]
  layout: wide_room
robot:
  start: {x: 2.5, y: 2.6, yaw: -1.5708}
  jitter: {x_m: 0.15, y_m: 0.1, yaw_rad: 0.1}
objects:
  - name: wardrobe
    category: cabinet
    pose: {x: 2.5, y: 0.35, yaw: 1.5708}
    jitter: {x_m: 0.3, yaw_rad: 0.1}
    size_m: [1.0, 0.5, 1.4]
hidden:
  - name: toy
    category: toy
    inside: wardrobe
