title: An upside-down box on the table hides what is under it; flip it.
task: explore
robot_xy_m: [0.0, 0.0]
nodes:
  - {id: 1, label: table, explored: true, centroid: [1.2, -0.8, 0.35]}
  - {id: 2, label: box, parent: 1, relation: "on", obstruction: true, centroid: [1.2, -0.8, 0.8]}
  - {id: 3, label: cup, parent: 1, relation: "on", centroid: [1.0, -0.6, 0.78]}
  - {id: 4, label: box, obstruction: true, centroid: [-1.5, 1.5, 0.1]}
answer:
  skill: flip
  node_id: 2
  reason: Box 2 is the nearest unexplored obstruction and a box is opened by flipping it.
  object_reason: The box on the table is the nearest unexplored obstruction and a box is opened by flipping it.
