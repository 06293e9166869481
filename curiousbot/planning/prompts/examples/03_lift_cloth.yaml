title: One cloth was lifted already; lift the other one.
task: explore
robot_xy_m: [0.5, 0.0]
history:
  - {skill: lift, node_id: 1, success: true}
nodes:
  - {id: 1, label: cloth, explored: true, centroid: [1.0, 0.5, 0.02]}
  - {id: 2, label: toy, parent: 1, relation: under, centroid: [1.0, 0.5, 0.05]}
  - {id: 3, label: cloth, obstruction: true, centroid: [1.4, -0.9, 0.02]}
answer:
  skill: lift
  node_id: 3
  reason: Cloth 1 is explored (a toy was under it); cloth 3 is still an obstruction.
  object_reason: One cloth was lifted already (a toy was under it); the other cloth is still an obstruction.
