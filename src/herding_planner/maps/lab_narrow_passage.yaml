name: lab_narrow_passage
description: >
  The 8 m x 5 m lab field of the paper's section 10.4 (Fig. 13): a wall across the
  middle of the field with a 1.3 m opening, narrower than the team's cage, so the
  herders must deform the cage to bring the sheep through; the goal is on the far side.
bounds: [0.0, 0.0, 8.0, 5.0]
robot_radius: 0.12
obstacles:
  - [3.8, 0.0, 4.2, 1.85]
  - [3.8, 3.15, 4.2, 5.0]
goal: [6.2, 1.5, 7.8, 3.5]
start:
  herders: [[1.6, 2.5], [1.0, 3.1], [0.4, 2.5], [1.0, 1.9]]
  sheep: [[1.0, 2.5]]
