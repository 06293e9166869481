name: body_push_sizes
task: push_boxes
description: >
  A big heavy carton (0.9 x 0.7 x 0.75 m, 12 kg) and a low small one (0.4 x 0.35 x 0.3 m)
  stand side by side at an angle to the robot; a ball hides behind the big one, a book
  behind the small one.
room:
  size_m: [5.5, 4.5]
  layout: storeroom
robot:
  start: {x: 1.0, y: 1.2, yaw: 0.5}
  jitter: {x_m: 0.1, y_m: 0.1, yaw_rad: 0.1}
objects:
  - name: big_carton
    category: large_box
    pose: {x: 3.2, y: 2.6, yaw: 0.6}
    jitter: {x_m: 0.15, y_m: 0.15, yaw_rad: 0.5}
    size_m: [0.9, 0.7, 0.75]
    mass_kg: 12.0
  - name: small_carton
    category: large_box
    pose: {x: 3.4, y: 1.0, yaw: -0.3}
    jitter: {x_m: 0.15, y_m: 0.1, yaw_rad: 0.8}
    size_m: [0.4, 0.35, 0.3]
    mass_kg: 2.0
hidden:
  - name: ball
    category: ball
    behind: big_carton
  - name: book
    category: book
    behind: small_carton
distractors:
  count: [0, 2]
  categories: [cup, toy]
