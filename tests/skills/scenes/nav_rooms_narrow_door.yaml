name: nav_rooms_narrow_door
task: household
description: >
  Two rooms joined by a 1.1 m doorway near the south wall (the 1.12 x 0.66 m body passes
  it only lengthwise). The crate to flip is in the far room, against its north wall; the
  low table stands in the far room's north-east corner; the blanket in the start room.
room:
  size_m: [8.0, 4.5]
  layout: two_rooms
  partitions:  # the wall at x = 3.6 m, with a doorway for y in [0.6, 1.7]
    - {start: [3.6, 0.0], end: [3.6, 0.6]}
    - {start: [3.6, 1.7], end: [3.6, 4.5]}
  floor_rgb: [0.50, 0.46, 0.40]
  wall_rgb: [0.84, 0.84, 0.80]
robot:
  start: {x: 1.4, y: 2.6, yaw: -0.4}
  jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.08}
objects:
  # start room
  - name: sofa
    category: sofa
    pose: {x: 0.45, y: 1.2}
  - name: chair
    category: chair
    pose: {x: 2.6, y: 4.0, yaw: -0.8}
    jitter: {x_m: 0.1, y_m: 0.05, yaw_rad: 0.3}
  - name: blanket
    category: blanket
    pose: {x: 2.4, y: 0.45}
  # far room
  - name: crate
    category: box
    pose: {x: 5.0, y: 3.9}
    jitter: {x_m: 0.1, y_m: 0.05, yaw_rad: 0.5}
  - name: low_table
    category: table
    pose: {x: 6.8, y: 3.5}
    jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.08}
    size_m: [1.0, 0.7, 0.45]
    skirt_m: 0.31
  - name: shelf
    category: shelf
    pose: {x: 7.78, y: 1.0, yaw: 3.14159}
hidden:
  - name: ball
    category: ball
    inside: crate
  - name: toy
    category: toy
    under: low_table
