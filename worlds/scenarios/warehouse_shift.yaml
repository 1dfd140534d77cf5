# warehouse_shift: a lifelong fleet working a shift, for throughput and coordination studies.
# warehouse_large's floor and shelves (60 m x 40 m, 4 x 2 blocks of four rows of four 2 m
# units, 2.5 m aisles, 4 m cross aisles) with 60 pick stations in the aisles, 12 drop
# stations along the south wall and 4 charge and 20 park stations along the north wall.
# 80 diffbots start spread over the floor; orders arrive at 6000 an hour, more than the
# fleet can serve, so throughput is what the fleet and its coordination allow. Idle robots
# drive to park stations. Three people and a forklift move through the cross aisles and the
# north band. Sweep the fleet size with `aisle run warehouse_shift --set fleet.count=N`.

name: warehouse_shift
seed: 12
floor:
  size: [60.0, 40.0]
  resolution: 0.1

warehouse:
  blocks: [4, 2]
  rows_per_block: 4
  shelves_per_row: 4
  shelf: {length: 2.0, depth: 1.0, height: 2.2}
  aisle: 2.5
  cross_aisle: 4.0
  origin: [8.0, 6.5]
  walls: {thickness: 0.2, height: 3.0}
  stations: {pick: 60, drop: 12, charge: 4, park: 20}

fleet: {count: 80, spec: diffbot, start: spread}
orders: {rate_per_hour: 6000, pick: any, drop: any}
assign: nearest-idle
coordination: pibt  # none | right-of-way | pibt (see docs/scenarios.md)

moving:
  - name: person_1
    kind: person
    cylinder: {radius: 0.3, height: 1.8}
    waypoints: [[10.0, 35.3], [50.0, 35.3]]
    speed: 1.0
    mode: loop
  - name: person_2
    kind: person
    cylinder: {radius: 0.3, height: 1.8}
    waypoints: [[18.0, 4.8], [18.0, 35.3]]
    speed: 0.8
    mode: loop
  - name: person_3
    kind: person
    cylinder: {radius: 0.3, height: 1.8}
    waypoints: [[30.0, 4.8], [42.0, 4.8], [42.0, 35.3], [30.0, 35.3]]
    speed: 1.2
    mode: loop
  - name: forklift_1
    kind: forklift
    box: [2.0, 1.0, 2.0]
    waypoints: [[10.0, 20.0], [50.0, 20.0]]
    speed: 1.5
    mode: loop

episode:
  max_time: 1800
  on_done: park                # a robot without an order drives to a free park station

planner:
  global: astar-improved
  local: apf-improved-sa-vtp
