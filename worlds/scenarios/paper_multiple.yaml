# paper_multiple: the "multiple" obstacle scale of the seed paper's Table II for the local
# planner: 16 rectangles 1.5 m wide on a 10 m x 10 m floor, the same as
# worlds.paper_maps.table2_obstacles("multiple") (lengths and orientations from a fixed seed,
# 0.05 m lattice, discs of 0.8 m round start and goal kept free, goal reachable for a 0.3 m
# robot). One diffbot goes from (1, 1) to (9, 9).

name: paper_multiple
seed: 16
floor:
  size: [10.0, 10.0]
  resolution: 0.05

obstacles:
  - {name: rect_1, box: [1.75, 1.5, 1.0], pose: [6.175, 4.5]}
  - {name: rect_2, box: [1.75, 1.5, 1.0], pose: [8.625, 4.05]}
  - {name: rect_3, box: [1.85, 1.5, 1.0], pose: [0.975, 6.7]}
  - {name: rect_4, box: [1.6, 1.5, 1.0], pose: [4.35, 4.0]}
  - {name: rect_5, box: [2.0, 1.5, 1.0], pose: [4.65, 8.3]}
  - {name: rect_6, box: [1.5, 1.95, 1.0], pose: [7.4, 0.975]}
  - {name: rect_7, box: [1.9, 1.5, 1.0], pose: [7.3, 6.55]}
  - {name: rect_8, box: [1.75, 1.5, 1.0], pose: [2.175, 3.6]}
  - {name: rect_9, box: [1.55, 1.5, 1.0], pose: [5.375, 6.35]}
  - {name: rect_10, box: [1.5, 1.6, 1.0], pose: [5.4, 2.3]}
  - {name: rect_11, box: [1.5, 1.65, 1.0], pose: [3.55, 5.825]}
  - {name: rect_12, box: [1.55, 1.5, 1.0], pose: [1.925, 8.55]}
  - {name: rect_13, box: [1.75, 1.5, 1.0], pose: [3.175, 1.8]}
  - {name: rect_14, box: [1.5, 1.5, 1.0], pose: [9.2, 1.5]}
  - {name: rect_15, box: [1.5, 1.6, 1.0], pose: [7.4, 9.1]}
  - {name: rect_16, box: [1.5, 1.55, 1.0], pose: [9.25, 5.825]}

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
