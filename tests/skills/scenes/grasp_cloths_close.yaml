name: grasp_cloths_close
task: lift_cloth
description: >
  Two cloths lying close together (their edges 0.1-0.3 m apart) and a third, small one
  beyond them, a few small things about; a toy hides under one. Checks that lift carries
  a cloth onto free floor and not onto its neighbour (which would hide what that one
  covers), and stands where the neighbours leave room.
room:
  size_m: [6.0, 4.6]
  layout: wide_hall
robot:
  start: {x: 1.2, y: 2.3, yaw: 0.0}
  jitter: {x_m: 0.15, y_m: 0.2, yaw_rad: 0.2}
objects:
  - name: left_cloth
    category: cloth
    pose: {x: 3.2, y: 2.75}
    jitter: {x_m: 0.1, y_m: 0.05, yaw_rad: 0.5}
  - name: right_cloth
    category: cloth
    pose: {x: 3.25, y: 1.9}
    size_m: [0.5, 0.5, 0.02]
    jitter: {x_m: 0.1, y_m: 0.05, yaw_rad: 0.5}
    rgb: [0.75, 0.30, 0.55]
  - name: far_cloth
    category: cloth
    pose: {x: 4.6, y: 2.4}
    size_m: [0.45, 0.45, 0.02]
    jitter: {x_m: 0.1, y_m: 0.2, yaw_rad: 1.57}
    rgb: [0.30, 0.65, 0.45]
  - name: blanket
    category: blanket
    pose: {x: 1.2, y: 4.0}
hidden:
  - name: toy
    category: toy
    under: [left_cloth, right_cloth, far_cloth]
distractors:
  count: [1, 3]
  categories: [ball, cup, book]
