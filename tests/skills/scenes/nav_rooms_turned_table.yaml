name: nav_rooms_turned_table
task: household
description: >
  Two rooms one behind the other, joined by a 1.4 m doorway in a wall at y = 2.6 m; the
  robot starts in the south room (a chair, the blanket). In the north room a long low table
  (1.2 x 0.6 x 0.42 m, a 0.10 m gap under its apron) stands turned about 0.7 rad near the
  east wall with a ball and a toy under it side by side, a crate to flip by the west wall.
room:
  size_m: [5.5, 6.0]
  layout: two_rooms
  partitions:  # the wall at y = 2.6 m, with a doorway for x in [1.0, 2.4]
    - {start: [0.0, 2.6], end: [1.0, 2.6]}
    - {start: [2.4, 2.6], end: [5.5, 2.6]}
  floor_rgb: [0.50, 0.44, 0.38]
  wall_rgb: [0.85, 0.83, 0.79]
robot:
  start: {x: 2.6, y: 1.2, yaw: 2.4}
  jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.08}
objects:
  # south room
  - name: chair
    category: chair
    pose: {x: 4.4, y: 1.0, yaw: 2.8}
    jitter: {x_m: 0.1, y_m: 0.05, yaw_rad: 0.3}
  - name: blanket
    category: blanket
    pose: {x: 0.9, y: 0.7}
  # north room
  - name: low_table
    category: table
    pose: {x: 3.9, y: 4.5, yaw: 0.7}
    jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.15}
    size_m: [1.2, 0.6, 0.42]
    skirt_m: 0.28
  - name: crate
    category: box
    pose: {x: 0.7, y: 5.0}
    jitter: {x_m: 0.05, y_m: 0.1, yaw_rad: 0.5}
hidden:
  - name: ball
    category: ball
    inside: crate
  - name: toy
    category: toy
    under: low_table
  - name: marble
    category: ball
    under: low_table
