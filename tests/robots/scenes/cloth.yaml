name: robot_test_cloth
description: One cloth draped over a toy, in front of the robot.
room: {size_m: [4.0, 3.0]}
robot: {start: {x: 1.0, y: 1.5, yaw: 0.0}}
objects:
  - name: cloth
    category: cloth
    pose: {x: 2.4, y: 1.5}
hidden:
  - name: toy
    category: toy
    under: cloth
