name: two_rooms
task: household
description: >
  Two rooms joined by a 1.5 m doorway. The robot starts in the west room (a sofa, a chair,
  an upside-down crate with a ball inside: flip it). A toy lies under a low table with an
  apron in the east room, which no look-around from the start can see: drive through the
  doorway and sit down to look under the table. The blanket is in the east room too.
room:
  size_m: [8.0, 4.5]
  layout: two_rooms
  partitions:  # the wall at x = 4 m, with a doorway for y in [2.4, 3.9]
    - {start: [4.0, 0.0], end: [4.0, 2.4]}
    - {start: [4.0, 3.9], end: [4.0, 4.5]}
  floor_rgb: [0.52, 0.44, 0.36]
  wall_rgb: [0.86, 0.84, 0.78]
robot:
  start: {x: 1.1, y: 1.3, yaw: 0.6}
  jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.08}
objects:
  # west room
  - name: sofa
    category: sofa
    pose: {x: 0.45, y: 3.3}
  - name: crate
    category: box
    pose: {x: 2.2, y: 3.3}
    jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.5}
  - name: chair
    category: chair
    pose: {x: 3.3, y: 0.6, yaw: 2.3}
    jitter: {x_m: 0.1, y_m: 0.05, yaw_rad: 0.3}
  # east room
  - name: low_table
    category: table
    pose: {x: 6.2, y: 1.1}
    jitter: {x_m: 0.15, y_m: 0.1, yaw_rad: 0.08}
    size_m: [1.0, 0.7, 0.45]
    skirt_m: 0.31  # as the household coffee table: seen under only by a sitting robot
  - name: cup
    category: cup
    pose: {x: 6.05, y: 1.2}
    on_top_of: low_table
  - name: shelf
    category: shelf
    pose: {x: 7.78, y: 3.3, yaw: 3.14159}
  - name: book
    category: book
    pose: {x: 7.78, y: 3.2, yaw: 0.1}
    on_top_of: shelf
  - name: blanket
    category: blanket
    pose: {x: 6.6, y: 3.95}
hidden:
  - name: ball
    category: ball
    inside: crate
  - name: toy
    category: toy
    under: low_table
