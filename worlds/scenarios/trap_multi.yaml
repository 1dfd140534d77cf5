# trap_multi: a concave local minimum made of three boxes. A U-shaped pocket (back wall
# x 6.5..7.0, y 3.5..6.5; arms x 4.5..6.5 at y 3.5..4.0 and 6.0..6.5) opens west toward the
# start (1, 5); the goal (9, 5) is 2 m behind the back wall. The robot is drawn into the
# pocket, and random annealing steps alone tend to stay inside: leaving needs the virtual
# target. Mirror-symmetric about y = 5. Same geometry as worlds.paper_maps.trap_multi().

name: trap_multi
seed: 1
floor:
  size: [10.0, 10.0]
  resolution: 0.05

obstacles:
  - {name: u_back, box: [0.5, 3.0, 1.0], pose: [6.75, 5.0]}
  - {name: u_south, box: [2.0, 0.5, 1.0], pose: [5.5, 3.75]}
  - {name: u_north, box: [2.0, 0.5, 1.0], pose: [5.5, 6.25]}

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
