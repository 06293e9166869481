name: grasp_cloth_corner
task: lift_cloth
description: >
  One cloth in a corner of a small room (its edges 0.35-0.45 m from both walls), a larger
  one along the north wall and a blanket; a toy hides under one cloth. Checks that lift
  stands where the walls leave room for the body and carries the cloth away from them
  onto free floor, not against a wall.
room:
  size_m: [5.0, 4.0]
  layout: hall
robot:
  start: {x: 1.2, y: 2.0, yaw: 0.0}
  jitter: {x_m: 0.15, y_m: 0.15, yaw_rad: 0.2}
objects:
  - name: corner_cloth
    category: cloth
    pose: {x: 4.25, y: 0.75}
    size_m: [0.55, 0.5, 0.02]
    jitter: {x_m: 0.05, y_m: 0.05, yaw_rad: 0.8}
  - name: wall_cloth
    category: cloth
    pose: {x: 3.0, y: 3.3}
    size_m: [0.75, 0.65, 0.02]
    mass_kg: 0.3
    jitter: {x_m: 0.2, y_m: 0.05, yaw_rad: 0.4}
    rgb: [0.75, 0.30, 0.55]
  - name: blanket
    category: blanket
    pose: {x: 1.0, y: 3.4}
hidden:
  - name: toy
    category: toy
    under: [corner_cloth, wall_cloth]
distractors:
  count: [0, 2]
  categories: [ball, cup, book]
