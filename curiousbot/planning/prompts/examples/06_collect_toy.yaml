title: The task is to collect objects and nothing is left to explore; collect the nearest one.
task: collect
robot_xy_m: [0.0, 0.0]
history:
  - {skill: open, node_id: 3, success: true}
nodes:
  - {id: 1, label: drawer_unit, explored: true, centroid: [1.5, -1.0, 0.4]}
  - {id: 2, label: drawer, parent: 1, relation: of, explored: true, centroid: [1.3, -1.0, 0.5]}
  - {id: 3, label: handle, parent: 2, relation: of, explored: true, centroid: [1.2, -1.0, 0.55]}
  - {id: 4, label: toy, parent: 2, relation: inside, centroid: [1.45, -1.0, 0.5]}
  - {id: 5, label: blanket, centroid: [-0.5, 1.0, 0.01]}
  - {id: 6, label: ball, parent: 5, relation: "on", centroid: [-0.5, 1.0, 0.05]}
answer:
  skill: collect
  node_id: 4
  reason: Nothing is left to explore; the toy inside the drawer is not on the blanket yet (the ball already is).
