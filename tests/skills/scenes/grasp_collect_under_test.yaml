name: grasp_collect_under_test
task: custom
description: >
  A toy under the middle of a coffee table with an apron that leaves a 0.22 m gap, and a
  blanket, in a small room (tests: collect reaches under the table sitting).
room:
  size_m: [4.5, 4.0]
robot:
  start: {x: 0.8, y: 0.9, yaw: 0.5}
objects:
  - name: coffee_table
    category: table
    pose: {x: 2.6, y: 1.9}
    size_m: [1.0, 0.7, 0.45]
    skirt_m: 0.19
  - name: blanket
    category: blanket
    pose: {x: 1.2, y: 3.3}
hidden:
  - name: toy
    category: toy
    under: coffee_table
