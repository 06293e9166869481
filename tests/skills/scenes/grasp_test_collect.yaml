name: grasp_test_collect
task: custom
description: A toy on the floor and a blanket, in a small room (tests).
room:
  size_m: [4.0, 3.5]
robot:
  start: {x: 1.0, y: 1.4, yaw: 0.3}
objects:
  - name: toy
    category: toy
    pose: {x: 2.5, y: 1.2, yaw: 0.7}
  - name: blanket
    category: blanket
    pose: {x: 2.2, y: 2.6, yaw: 0.2}
