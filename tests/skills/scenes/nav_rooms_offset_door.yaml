name: nav_rooms_offset_door
task: household
description: >
  Two rooms of unequal size joined by a 1.3 m doorway in the middle of a wall at
  x = 5 m; the far room is the smaller one. The low table stands in the middle of the far
  room, the crate in the start room's south-east corner, the blanket next to the doorway
  on the start room's side (a flat thing beside the way through).
room:
  size_m: [8.5, 4.5]
  layout: two_rooms
  partitions:  # the wall at x = 5 m, with a doorway for y in [1.6, 2.9]
    - {start: [5.0, 0.0], end: [5.0, 1.6]}
    - {start: [5.0, 2.9], end: [5.0, 4.5]}
  floor_rgb: [0.55, 0.47, 0.38]
  wall_rgb: [0.86, 0.84, 0.78]
robot:
  start: {x: 1.5, y: 2.2, yaw: 0.2}
  jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.08}
objects:
  # start room
  - name: sofa
    category: sofa
    pose: {x: 0.45, y: 3.5}
  - name: crate
    category: box
    pose: {x: 4.2, y: 0.55}
    jitter: {x_m: 0.1, y_m: 0.05, yaw_rad: 0.5}
  - name: chair
    category: chair
    pose: {x: 2.8, y: 3.9, yaw: -1.2}
    jitter: {x_m: 0.1, y_m: 0.05, yaw_rad: 0.3}
  - name: blanket
    category: blanket
    pose: {x: 4.45, y: 3.75}
  # far room
  - name: low_table
    category: table
    pose: {x: 6.9, y: 2.0}
    jitter: {x_m: 0.15, y_m: 0.15, yaw_rad: 0.1}
    size_m: [1.0, 0.7, 0.45]
    skirt_m: 0.31
  - name: cup
    category: cup
    pose: {x: 6.8, y: 2.1}
    on_top_of: low_table
hidden:
  - name: ball
    category: ball
    inside: crate
  - name: toy
    category: toy
    under: low_table
