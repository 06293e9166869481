title: A closed cabinet is an obstruction; open it through its handle.
task: explore
robot_xy_m: [0.0, 0.0]
nodes:
  - {id: 1, label: cabinet, obstruction: true, centroid: [1.6, 0.4, 0.45]}
  - {id: 2, label: door, parent: 1, relation: of, centroid: [1.35, 0.4, 0.45]}
  - {id: 3, label: handle, parent: 2, relation: of, centroid: [1.3, 0.55, 0.6]}
  - {id: 4, label: sofa, centroid: [-1.0, 1.2, 0.4]}
answer:
  skill: open
  node_id: 3
  reason: The cabinet is an unexplored obstruction; open it through the handle of its door.
