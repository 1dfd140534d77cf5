# warehouse_small: a small warehouse for quick fleet runs and demos. 24 m x 16 m with outer
# walls; two shelf blocks of two rows of three 2 m units (four shelf rows, 12 units), a 3 m
# cross aisle between the blocks. Three diffbots start on the west side: two run short
# pick-then-drop queues, one drives to the park station. One person walks a loop through the
# cross aisle and round the east block.

name: warehouse_small
seed: 7
floor:
  size: [24.0, 16.0]
  resolution: 0.1

warehouse:
  blocks: [2, 1]
  rows_per_block: 2
  shelves_per_row: 3
  shelf: {length: 2.0, depth: 1.0, height: 2.0}
  aisle: 2.5
  cross_aisle: 3.0
  origin: [4.5, 5.0]
  walls: {thickness: 0.2, height: 2.5}
  stations: {pick: 6, drop: 2, charge: 1, park: 1}

robots:
  - id: r1
    spec: diffbot
    start: [2.0, 6.0, 0]
    tasks: [pick_1, drop_1]
  - id: r2
    spec: diffbot
    start: [2.0, 7.5, 0]
    tasks: [pick_2, pick_3, drop_2]
  - id: r3
    spec: diffbot
    start: [2.0, 9.0, 0]
    goal: park_1

moving:
  - name: person_1
    kind: person
    cylinder: {radius: 0.3, height: 1.8}
    waypoints: [[12.0, 3.5], [12.0, 11.0], [21.8, 11.0], [21.8, 3.5]]
    speed: 1.0
    mode: loop

episode:
  max_time: 120

planner:
  global: astar-improved
  local: apf-improved-sa-vtp
