name: lab_clutter
description: >
  The 8 m x 5 m lab field with five box obstacles (0.4-0.8 m) scattered between the
  start on the left and the goal on the right, like the paper's maps 1-3 (Fig. 10).
bounds: [0.0, 0.0, 8.0, 5.0]
robot_radius: 0.12
obstacles:
  - [2.4, 0.6, 3.0, 1.4]
  - [2.6, 3.4, 3.2, 4.4]
  - [4.2, 1.9, 4.8, 2.7]
  - [5.4, 0.3, 6.0, 1.1]
  - [5.6, 3.6, 6.4, 4.3]
goal: [6.6, 1.6, 7.8, 3.4]
start:
  herders: [[1.6, 2.5], [1.0, 3.1], [0.4, 2.5], [1.0, 1.9]]
  sheep: [[1.0, 2.5]]
