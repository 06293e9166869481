name: robot_test_drawer
description: A dresser against the east wall; a cup in its top drawer. The robot faces it.
room: {size_m: [4.0, 3.0]}
robot: {start: {x: 2.2, y: 1.5, yaw: 0.0}}
objects:
  - name: dresser
    category: drawer_unit
    pose: {x: 3.7, y: 1.5, yaw: 3.14159}
    drawers: 3
hidden:
  - name: cup
    category: cup
    inside: dresser/drawer_2
