name: grasp_test_cloth
task: lift_cloth
description: One cloth with a toy under it, in a small room (tests).
room:
  size_m: [4.0, 3.5]
robot:
  start: {x: 1.0, y: 1.75, yaw: 0.0}
objects:
  - name: sheet
    category: cloth
    pose: {x: 2.6, y: 1.75, yaw: 0.3}
hidden:
  - name: toy
    category: toy
    under: sheet
