title: Every obstruction has been resolved; the exploration is done.
task: explore
robot_xy_m: [0.8, 0.2]
history:
  - {skill: lift, node_id: 1, success: true}
  - {skill: open, node_id: 5, success: true}
nodes:
  - {id: 1, label: cloth, explored: true, centroid: [0.5, 1.0, 0.02]}
  - {id: 2, label: ball, parent: 1, relation: under, centroid: [0.5, 1.0, 0.05]}
  - {id: 3, label: cabinet, explored: true, centroid: [1.8, -0.5, 0.45]}
  - {id: 4, label: door, parent: 3, relation: of, explored: true, centroid: [1.6, -0.5, 0.45]}
  - {id: 5, label: handle, parent: 4, relation: of, explored: true, centroid: [1.58, -0.35, 0.6]}
  - {id: 6, label: bottle, parent: 3, relation: inside, centroid: [1.8, -0.5, 0.3]}
  - {id: 7, label: sofa, centroid: [-1.5, -1.0, 0.4]}
answer:
  skill: done
  node_id: null
  reason: No unexplored obstruction is left and the task does not ask to collect objects.
