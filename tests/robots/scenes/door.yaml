name: robot_test_door
description: One cabinet against the east wall, its door facing the robot.
room: {size_m: [4.0, 3.5]}
robot: {start: {x: 1.0, y: 1.75, yaw: 0.0}}
objects:
  - name: cabinet
    category: cabinet
    pose: {x: 3.7, y: 1.75, yaw: 3.14159}
