name: body_sit_square
task: check_underneath
description: >
  A square side table (1.0 x 1.0 x 0.55 m) with a deep apron (0.18 m gap) turned any way
  in a small room, a cup on top, a book under it.
room:
  size_m: [3.6, 3.2]
  layout: small_square
robot:
  start: {x: 0.9, y: 1.0, yaw: 0.5}
  jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.1}
objects:
  - name: side_table
    category: table
    pose: {x: 2.3, y: 2.0}
    jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 3.14159}
    size_m: [1.0, 1.0, 0.55]
    skirt_m: 0.33
  - name: cup
    category: cup
    pose: {x: 2.3, y: 2.1}
    on_top_of: side_table
hidden:
  - name: book
    category: book
    under: side_table
