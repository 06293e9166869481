name: check_underneath
task: check_underneath
description: >
  A low table with an apron stands in an alcove; a ball lies beneath it, out of sight of a
  standing robot. Sit down to look under the table. A cup and a book stand on top.
room:
  size_m: [3.5, 3.0]
  layout: alcove
  floor_rgb: [0.45, 0.50, 0.55]
  wall_rgb: [0.86, 0.80, 0.70]
robot:
  start: {x: 0.85, y: 1.5, yaw: 0.0}
  jitter: {y_m: 0.1, yaw_rad: 0.05}
objects:
  - name: table
    category: table
    pose: {x: 2.4, y: 1.5}
    jitter: {y_m: 0.15, yaw_rad: 0.1}
    size_m: [1.2, 0.8, 0.45]
    skirt_m: 0.25
  - name: cup
    category: cup
    pose: {x: 2.3, y: 1.3}
    jitter: {x_m: 0.1, y_m: 0.1}
    on_top_of: table
  - name: book
    category: book
    pose: {x: 2.45, y: 1.75, yaw: 0.4}
    on_top_of: table
hidden:
  - name: ball
    category: ball
    under: table
