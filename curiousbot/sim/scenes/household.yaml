name: household
task: household
description: >
  A living-room corner: a sofa, a low coffee table with an apron (a toy lies under it: the
  apron hides it from a standing robot within 1 m; sitting shows it, and so does the gap
  from further off), a cabinet (a cup inside; open it), a bookshelf, a chair and a blanket.
room:
  size_m: [5.0, 4.5]
  layout: corner
  walls: [north, east]
  floor_rgb: [0.55, 0.40, 0.30]
  wall_rgb: [0.90, 0.86, 0.78]
robot:
  start: {x: 1.6, y: 1.0, yaw: 0.72}
  jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.06}
objects:
  - name: sofa
    category: sofa
    pose: {x: 2.0, y: 4.0, yaw: -1.5708}
  - name: coffee_table
    category: table
    pose: {x: 2.2, y: 2.85}
    jitter: {x_m: 0.1, y_m: 0.05}
    size_m: [1.0, 0.7, 0.45]
    # a 0.19 m apron leaves a 0.22 m gap: the toy (0.12 m) comes out under it (collect
    # reaches in sitting); hidden standing within 1 m, seen standing 1.3-2.8 m away
    skirt_m: 0.19
  - name: cabinet
    category: cabinet
    pose: {x: 4.7, y: 2.0, yaw: 3.14159}
    jitter: {y_m: 0.1}
  - name: shelf
    category: shelf
    pose: {x: 4.78, y: 3.6, yaw: 3.14159}
  - name: book
    category: book
    pose: {x: 4.78, y: 3.5, yaw: 0.1}
    on_top_of: shelf
  - name: chair
    category: chair
    pose: {x: 3.6, y: 1.0, yaw: 2.5}
  - name: blanket
    category: blanket
    pose: {x: 0.9, y: 3.4}
hidden:
  - name: toy
    category: toy
    under: coffee_table
  - name: cup
    category: cup
    inside: cabinet
distractors:
  count: [1, 2]
  categories: [ball, shoe]
