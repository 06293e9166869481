name: robot_test_chair
description: A chair with a shoe behind it, facing the robot.
room: {size_m: [4.5, 3.0]}
robot: {start: {x: 1.0, y: 1.5, yaw: 0.0}}
objects:
  - name: chair
    category: chair
    pose: {x: 2.6, y: 1.5, yaw: 0.0}
hidden:
  - name: shoe
    category: shoe
    behind: chair
