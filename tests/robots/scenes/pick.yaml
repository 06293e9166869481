name: robot_test_pick
description: A toy on the floor in front of the robot and a blanket to its left.
room: {size_m: [4.0, 3.0]}
robot: {start: {x: 1.0, y: 1.5, yaw: 0.0}}
objects:
  - name: toy
    category: toy
    pose: {x: 2.0, y: 1.5}
  - name: blanket
    category: blanket
    pose: {x: 2.0, y: 2.4}
