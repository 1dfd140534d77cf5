# trap_single: the classic single-obstacle local minimum of the potential field. A wall
# 0.5 m x 2.0 m stands squarely across the straight line from the start (1, 5) to the goal
# (9, 5), centred on it at (5, 5); the map is mirror-symmetric about y = 5, so on the line the
# attraction and the repulsion point along x and cancel in front of the wall. Plain APF stops
# there; annealing should escape. Same geometry as worlds.paper_maps.trap_single().

name: trap_single
seed: 1
floor:
  size: [10.0, 10.0]
  resolution: 0.05

obstacles:
  - {name: wall, box: [0.5, 2.0, 1.0], pose: [5.0, 5.0]}

robots:
  - id: r1
    spec: diffbot
    start: [1.0, 5.0, 0]
    goal: [9.0, 5.0]

planner:
  global: astar-improved
  local: apf-improved-sa-vtp

episode:
  max_time: 60
