name: lab_empty
description: The empty 8 m x 5 m lab field of the paper's section 10.1 (Fig. 7).
bounds: [0.0, 0.0, 8.0, 5.0]
robot_radius: 0.12
goal: [6.0, 1.5, 7.6, 3.5]
start:
  herders: [[1.6, 2.5], [1.0, 3.1], [0.4, 2.5], [1.0, 1.9]]
  sheep: [[1.0, 2.5]]
