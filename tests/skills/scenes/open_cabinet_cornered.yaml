name: open_cabinet_cornered
task: custom
description: A cabinet pushed into a corner, its hinge side 5 cm from the north wall (facing west); the base cannot follow the door round its hinge far, and must not hit the wall trying. A toy inside.
room:
  size_m: [4.0, 3.5]
  layout: small_square
robot:
  start: {x: 1.4, y: 2.2, yaw: 0.4}
  jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.1}
objects:
  - name: cabinet
    category: cabinet
    pose: {x: 3.72, y: 3.14, yaw: 3.14159}
    jitter: {yaw_rad: 0.03}
hidden:
  - name: toy
    category: toy
    inside: cabinet
