name: push_boxes
task: push_boxes
description: >
  Two large cartons and a chair stand in an L-shaped room; a shoe hides behind one carton
  and a toy behind the chair. Push them aside to see behind.
room:
  size_m: [5.0, 5.0]
  layout: l_shaped
  partitions:
    - {start: [3.8, 3.6], end: [5.0, 3.6]}
    - {start: [3.8, 3.6], end: [3.8, 5.0]}
  floor_rgb: [0.58, 0.48, 0.38]
robot:
  start: {x: 0.9, y: 1.6, yaw: 0.0}
  jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.08}
objects:
  - name: carton_a
    category: large_box
    pose: {x: 3.1, y: 1.0}
    jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.3}
  - name: carton_b
    category: large_box
    pose: {x: 3.2, y: 1.95}
    jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.3}
    rgb: [0.62, 0.50, 0.34]
  - name: chair
    category: chair
    pose: {x: 3.0, y: 2.85, yaw: -2.6}
    jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.3}
hidden:
  - name: shoe
    category: shoe
    behind: [carton_a, carton_b]
  - name: toy
    category: toy
    behind: chair
distractors:
  count: [0, 1]
  categories: [ball, cup]
