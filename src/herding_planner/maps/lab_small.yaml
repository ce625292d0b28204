name: lab_small
description: >
  A small 4 m x 3 m field without obstacles, for quick closed-loop runs and tests: the
  flock starts on the left, the goal is on the right.
bounds: [0.0, 0.0, 4.0, 3.0]
robot_radius: 0.12
obstacles: []
goal: [2.7, 0.9, 3.8, 2.1]
start:
  herders: [[1.6, 1.5], [1.0, 2.1], [0.4, 1.5], [1.0, 0.9]]
  sheep: [[1.0, 1.5]]
