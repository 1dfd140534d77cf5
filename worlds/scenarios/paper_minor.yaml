# paper_minor: the "minor" obstacle scale of the seed paper's Table II for the local
# planner: 6 rectangles 1.5 m wide on a 10 m x 10 m floor, the same as
# worlds.paper_maps.table2_obstacles("minor") (lengths and orientations from a fixed seed,
# 0.05 m lattice, discs of 0.8 m round start and goal kept free, goal reachable for a 0.3 m
# robot). One diffbot goes from (1, 1) to (9, 9).

name: paper_minor
seed: 6
floor:
  size: [10.0, 10.0]
  resolution: 0.05

obstacles:
  - {name: rect_1, box: [1.5, 3.0, 1.0], pose: [2.0, 8.15]}
  - {name: rect_2, box: [2.6, 1.5, 1.0], pose: [7.4, 4.25]}
  - {name: rect_3, box: [1.5, 2.65, 1.0], pose: [3.35, 4.675]}
  - {name: rect_4, box: [3.5, 1.5, 1.0], pose: [4.9, 9.1]}
  - {name: rect_5, box: [1.5, 2.3, 1.0], pose: [5.15, 2.05]}
  - {name: rect_6, box: [2.55, 1.5, 1.0], pose: [6.075, 6.85]}

robots:
  - id: r1
    spec: diffbot
    start: [1.0, 1.0, 45]
    goal: [9.0, 9.0]

planner:
  global: astar-improved
  local: apf-improved-sa-vtp

episode:
  max_time: 60
