name: lab_corridor
description: >
  The 8 m x 5 m lab field split by two staggered walls into an S-shaped route from
  the bottom-left to the top-right corner (a cluttered lab map, like the paper's
  maps 4-5, Figs. 11-12).
bounds: [0.0, 0.0, 8.0, 5.0]
robot_radius: 0.12
obstacles:
  - [2.6, 0.0, 3.0, 3.0]
  - [5.0, 2.0, 5.4, 5.0]
goal: [6.4, 3.2, 7.8, 4.8]
start:
  herders: [[1.6, 1.4], [1.0, 2.0], [0.4, 1.4], [1.0, 0.8]]
  sheep: [[1.0, 1.4]]
