title: A chair stands in front of a closed cabinet; push the chair first.
task: explore
robot_xy_m: [0.0, 0.0]
nodes:
  - {id: 1, label: chair, obstruction: true, centroid: [1.2, 0.0, 0.45]}
  - {id: 2, label: cabinet, parent: 1, relation: behind, obstruction: true, centroid: [1.9, 0.0, 0.45]}
  - {id: 3, label: door, parent: 2, relation: of, centroid: [1.7, 0.0, 0.45]}
  - {id: 4, label: handle, parent: 3, relation: of, centroid: [1.68, 0.15, 0.6]}
answer:
  skill: push
  node_id: 1
  reason: The cabinet is behind the chair, so the chair has to be pushed aside before the cabinet can be opened.
