name: body_push_row
task: push_boxes
description: >
  Three obstructions in a row across the robot's view, close together (0.1-0.2 m
  apart): a carton, a smaller, lighter carton and a chair, the row 0.8 m from the east
  wall. A shoe hides behind the first carton, a book behind the second, a toy behind the
  chair. Each must be pushed along the row's free ends or into the gaps the others leave.
room:
  size_m: [4.5, 5.0]
  layout: row
robot:
  start: {x: 0.9, y: 2.4, yaw: 0.0}
  jitter: {x_m: 0.1, y_m: 0.15, yaw_rad: 0.1}
objects:
  - name: carton_a
    category: large_box
    pose: {x: 3.0, y: 1.3}
    jitter: {x_m: 0.08, y_m: 0.05, yaw_rad: 0.3}
  - name: carton_b
    category: large_box
    pose: {x: 3.0, y: 2.05}
    jitter: {x_m: 0.08, y_m: 0.05, yaw_rad: 0.3}
    size_m: [0.45, 0.45, 0.5]
    mass_kg: 3.0
  - name: chair
    category: chair
    pose: {x: 3.0, y: 2.85, yaw: 3.14159}
    jitter: {x_m: 0.08, y_m: 0.05, yaw_rad: 0.4}
hidden:
  - name: shoe
    category: shoe
    behind: carton_a
  - name: book
    category: book
    behind: carton_b
  - name: toy
    category: toy
    behind: chair
distractors:
  count: [0, 1]
  categories: [ball, cup]
