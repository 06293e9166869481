name: grasp_test_box
task: flip_boxes
description: One upside-down box, turned, with a toy under it, in a small room (tests).
room:
  size_m: [4.0, 3.5]
robot:
  start: {x: 1.0, y: 1.75, yaw: 0.0}
objects:
  - name: crate
    category: box
    pose: {x: 2.7, y: 1.6, yaw: 0.5}
hidden:
  - name: toy
    category: toy
    inside: crate
