title: The space under a table is unknown; sit down to look under it.
task: explore
robot_xy_m: [0.0, 0.0]
history:
  - {skill: push, node_id: 3, success: true}
nodes:
  - {id: 1, label: table, obstruction: true, centroid: [1.5, 1.0, 0.35]}
  - {id: 2, label: book, parent: 1, relation: "on", centroid: [1.4, 1.1, 0.72]}
  - {id: 3, label: large_box, explored: true, centroid: [-1.2, 0.5, 0.3]}
  - {id: 4, label: shoe, parent: 3, relation: behind, centroid: [-1.6, 0.5, 0.05]}
answer:
  skill: sit
  node_id: 1
  reason: The large box was pushed already; the table is the only obstruction left and sitting reveals what is under it.
