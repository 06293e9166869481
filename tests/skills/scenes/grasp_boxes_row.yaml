name: grasp_boxes_row
task: flip_boxes
description: >
  Three upside-down boxes of other sizes in a row across a narrow room, 0.6-0.7 m apart,
  the first 0.55 m from the south wall, with shoes, balls and cups dropped between them;
  a toy hides under one. Checks that flip finds a place the navigator can reach beside a
  box hemmed in by its neighbours, the wall and small things on the floor, and that a box
  left for later is tried again once flipping the others opened the way.
room:
  size_m: [4.6, 3.4]
  layout: studio
robot:
  start: {x: 0.9, y: 1.7, yaw: 0.0}
  jitter: {x_m: 0.1, y_m: 0.15, yaw_rad: 0.15}
objects:
  - name: near_box
    category: box
    pose: {x: 2.7, y: 0.75}
    size_m: [0.36, 0.3, 0.25]
    jitter: {x_m: 0.15, y_m: 0.05, yaw_rad: 0.6}
  - name: middle_box
    category: box
    pose: {x: 2.8, y: 1.45}
    size_m: [0.26, 0.26, 0.18]
    mass_kg: 0.35
    jitter: {x_m: 0.15, y_m: 0.05, yaw_rad: 0.8}
    rgb: [0.35, 0.60, 0.80]
  - name: far_box
    category: box
    pose: {x: 2.7, y: 2.15}
    size_m: [0.4, 0.34, 0.28]
    mass_kg: 0.9
    jitter: {x_m: 0.15, y_m: 0.08, yaw_rad: 0.6}
    rgb: [0.55, 0.75, 0.35]
hidden:
  - name: toy
    category: toy
    inside: [near_box, middle_box, far_box]
distractors:
  count: [2, 3]
  categories: [shoe, ball, cup]
