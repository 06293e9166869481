name: grasp_cloths
task: lift_cloth
description: >
  Three cloths of different sizes, turned any way, one near a wall, a blanket and a few
  small things about; a toy hides under one cloth. Checks that lift finds the middle, the
  lift and the carry from each cloth's own geometry and carries it onto free floor.
room:
  size_m: [6.5, 5.0]
  layout: hall
robot:
  start: {x: 1.2, y: 2.5, yaw: 0.0}
  jitter: {x_m: 0.15, y_m: 0.2, yaw_rad: 0.2}
objects:
  - name: small_cloth
    category: cloth
    pose: {x: 3.0, y: 1.3}
    size_m: [0.45, 0.42, 0.02]
    jitter: {x_m: 0.15, y_m: 0.1, yaw_rad: 1.57}
  - name: large_cloth
    category: cloth
    pose: {x: 3.6, y: 3.0}
    size_m: [0.95, 0.8, 0.02]
    mass_kg: 0.35
    jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 1.57}
    rgb: [0.75, 0.30, 0.55]
  - name: wall_cloth
    category: cloth
    pose: {x: 5.6, y: 1.2}
    jitter: {x_m: 0.1, y_m: 0.15, yaw_rad: 1.57}
    rgb: [0.30, 0.65, 0.45]
  - name: blanket
    category: blanket
    pose: {x: 1.3, y: 4.3}
hidden:
  - name: toy
    category: toy
    under: [small_cloth, large_cloth, wall_cloth]
distractors:
  count: [1, 3]
  categories: [ball, cup, book]
