# paper_moderate: the "moderate" obstacle scale of the seed paper's Table II for the local
# planner: 10 rectangles 1.5 m wide on a 10 m x 10 m floor, the same as
# worlds.paper_maps.table2_obstacles("moderate") (lengths and orientations from a fixed seed,
# 0.05 m lattice, discs of 0.8 m round start and goal kept free, goal reachable for a 0.3 m
# robot). One diffbot goes from (1, 1) to (9, 9).

name: paper_moderate
seed: 10
floor:
  size: [10.0, 10.0]
  resolution: 0.05

obstacles:
  - {name: rect_1, box: [2.0, 1.5, 1.0], pose: [7.5, 1.55]}
  - {name: rect_2, box: [1.5, 2.05, 1.0], pose: [5.55, 2.225]}
  - {name: rect_3, box: [1.5, 2.35, 1.0], pose: [4.35, 6.025]}
  - {name: rect_4, box: [1.7, 1.5, 1.0], pose: [2.55, 8.25]}
  - {name: rect_5, box: [1.5, 2.55, 1.0], pose: [8.1, 4.525]}
  - {name: rect_6, box: [1.5, 1.55, 1.0], pose: [1.6, 4.575]}
  - {name: rect_7, box: [1.5, 3.0, 1.0], pose: [6.0, 5.05]}
  - {name: rect_8, box: [1.6, 1.5, 1.0], pose: [8.6, 7.4]}
  - {name: rect_9, box: [2.55, 1.5, 1.0], pose: [2.375, 2.55]}
  - {name: rect_10, box: [2.65, 1.5, 1.0], pose: [5.325, 8.8]}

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
