name: robot_test_box
description: One open-top box upside down over a toy, in front of the robot.
room: {size_m: [4.0, 3.0]}
robot: {start: {x: 1.0, y: 1.5, yaw: 0.0}}
objects:
  - name: box
    category: box
    pose: {x: 2.4, y: 1.5}
hidden:
  - name: toy
    category: toy
    inside: box
