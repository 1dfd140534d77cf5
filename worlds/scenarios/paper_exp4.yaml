# paper_exp4: experiment 4 of the seed paper's global-planner test (Figs. 7-9, Table I).
# The 30 m x 30 m map is Aisle's deterministic stand-in (worlds/layouts.py, 1 m cells; the
# paper shows its map only as a figure): its 15 rectangles as boxes, the same as
# worlds.paper_maps.exp1_obstacles(). One point robot (radius 0.15 m) drives from pair 4's
# start cell (8, 29) to its goal cell (28, 4), the paper's 1-based cells, at their centres.
# The 0.5 m grid puts every box edge on a cell edge, so inflating by the robot's radius keeps
# the centres of all free 1 m cells free.

name: paper_exp4
seed: 4
floor:
  size: [30.0, 30.0]
  resolution: 0.5

obstacles:
  - {name: block_1, box: [3.0, 5.0, 1.0], pose: [6.5, 7.5]}
  - {name: block_2, box: [2.0, 8.0, 1.0], pose: [12.0, 6.0]}
  - {name: block_3, box: [5.0, 3.0, 1.0], pose: [18.5, 5.5]}
  - {name: block_4, box: [2.0, 9.0, 1.0], pose: [24.0, 9.5]}
  - {name: block_5, box: [6.0, 2.0, 1.0], pose: [9.0, 14.0]}
  - {name: block_6, box: [3.0, 7.0, 1.0], pose: [15.5, 13.5]}
  - {name: block_7, box: [7.0, 2.0, 1.0], pose: [22.5, 17.0]}
  - {name: block_8, box: [2.0, 7.0, 1.0], pose: [3.0, 19.5]}
  - {name: block_9, box: [4.0, 4.0, 1.0], pose: [10.0, 20.0]}
  - {name: block_10, box: [2.0, 6.0, 1.0], pose: [15.0, 24.0]}
  - {name: block_11, box: [4.0, 3.0, 1.0], pose: [21.0, 23.5]}
  - {name: block_12, box: [2.0, 4.0, 1.0], pose: [26.0, 26.0]}
  - {name: block_13, box: [3.0, 2.0, 1.0], pose: [11.5, 26.0]}
  - {name: block_14, box: [2.0, 5.0, 1.0], pose: [21.0, 10.5]}
  - {name: block_15, box: [2.0, 2.0, 1.0], pose: [27.0, 19.0]}

robots:
  - id: r1
    spec: point
    start: [7.5, 28.5]
    goal: [27.5, 3.5]

planner:
  global: astar-improved
  local: apf-improved-sa-vtp
