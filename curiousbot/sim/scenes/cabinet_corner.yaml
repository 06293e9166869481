name: cabinet_corner
task: household
description: A small room with one cabinet against the far wall; the robot faces it.
room:
  size_m: [4.0, 3.5]
  layout: small_square
robot:
  start: {x: 1.0, y: 1.75, yaw: 0.0}
objects:
  - name: cabinet
    category: cabinet
    pose: {x: 3.7, y: 1.75, yaw: 3.14159}
