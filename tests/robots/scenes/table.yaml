name: robot_test_table
description: A low table with an apron and a ball beneath it, in front of the robot.
room: {size_m: [3.5, 3.0]}
robot: {start: {x: 0.85, y: 1.5, yaw: 0.0}}
objects:
  - name: table
    category: table
    pose: {x: 2.4, y: 1.5}
    size_m: [1.2, 0.8, 0.45]
    skirt_m: 0.25
hidden:
  - name: ball
    category: ball
    under: table
