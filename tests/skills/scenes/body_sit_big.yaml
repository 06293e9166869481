name: body_sit_big
task: check_underneath
description: >
  A big work table (2.4 x 1.4 x 0.72 m) without an apron, turned at random, with a shoe
  under it near one end and a bottle under the other.
room:
  size_m: [6.0, 5.0]
  layout: workshop
robot:
  start: {x: 1.0, y: 1.2, yaw: 0.4}
  jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.1}
objects:
  - name: workbench
    category: table
    pose: {x: 3.4, y: 2.8, yaw: 0.3}
    jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.6}
    size_m: [2.4, 1.4, 0.72]
hidden:
  - name: shoe
    category: shoe
    under: workbench
  - name: bottle
    category: bottle
    under: workbench
