# warehouse_large: a fleet-scale warehouse for throughput and deadlock studies. 60 m x 40 m
# with outer walls; 4 x 2 shelf blocks, each of four rows of four 2 m units (128 units), 2.5 m
# aisles and 4 m cross aisles. 60 pick stations in the aisles, 10 drop stations along the south
# wall, 4 charge and 6 park stations along the north wall. 50 diffbots start in four columns in
# the free lanes west and east of the shelves (2 m apart, over 2.5 m from any shelf), each with
# a queue of 2 to 4 stations, pick before drop. Three people and a forklift move through the
# cross aisles and the north band.

name: warehouse_large
seed: 11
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
  stations: {pick: 60, drop: 10, charge: 4, park: 6}

robots:
  - {id: r01, spec: diffbot, start: [2.5, 8.0, 0], tasks: [pick_6, drop_3]}
  - {id: r02, spec: diffbot, start: [2.5, 10.0, 0], tasks: [pick_60, drop_9, pick_55, drop_2]}
  - {id: r03, spec: diffbot, start: [2.5, 12.0, 0], tasks: [pick_55, drop_2]}
  - {id: r04, spec: diffbot, start: [2.5, 14.0, 0], tasks: [pick_48, pick_38, drop_1]}
  - {id: r05, spec: diffbot, start: [2.5, 16.0, 0], tasks: [pick_13, drop_1, pick_1, drop_10]}
  - {id: r06, spec: diffbot, start: [2.5, 18.0, 0], tasks: [pick_36, drop_2, pick_31, drop_3]}
  - {id: r07, spec: diffbot, start: [2.5, 20.0, 0], tasks: [pick_50, drop_7, pick_27, drop_9]}
  - {id: r08, spec: diffbot, start: [2.5, 22.0, 0], tasks: [pick_22, drop_5]}
  - {id: r09, spec: diffbot, start: [2.5, 24.0, 0], tasks: [pick_10, drop_8]}
  - {id: r10, spec: diffbot, start: [2.5, 26.0, 0], tasks: [pick_23, drop_3]}
  - {id: r11, spec: diffbot, start: [2.5, 28.0, 0], tasks: [pick_30, pick_29, drop_10]}
  - {id: r12, spec: diffbot, start: [2.5, 30.0, 0], tasks: [pick_5, drop_7, pick_12, drop_3]}
  - {id: r13, spec: diffbot, start: [2.5, 32.0, 0], tasks: [pick_54, drop_4]}
  - {id: r14, spec: diffbot, start: [5.0, 8.0, 0], tasks: [pick_21, drop_2, pick_6, drop_7]}
  - {id: r15, spec: diffbot, start: [5.0, 10.0, 0], tasks: [pick_2, drop_5]}
  - {id: r16, spec: diffbot, start: [5.0, 12.0, 0], tasks: [pick_59, pick_17, drop_3]}
  - {id: r17, spec: diffbot, start: [5.0, 14.0, 0], tasks: [pick_7, drop_6, pick_20, drop_3]}
  - {id: r18, spec: diffbot, start: [5.0, 16.0, 0], tasks: [pick_30, pick_36, drop_6]}
  - {id: r19, spec: diffbot, start: [5.0, 18.0, 0], tasks: [pick_33, drop_4, pick_56, drop_10]}
  - {id: r20, spec: diffbot, start: [5.0, 20.0, 0], tasks: [pick_36, pick_8, drop_10]}
  - {id: r21, spec: diffbot, start: [5.0, 22.0, 0], tasks: [pick_37, drop_4, pick_4, drop_1]}
  - {id: r22, spec: diffbot, start: [5.0, 24.0, 0], tasks: [pick_52, pick_4, drop_1]}
  - {id: r23, spec: diffbot, start: [5.0, 26.0, 0], tasks: [pick_27, pick_41, drop_7]}
  - {id: r24, spec: diffbot, start: [5.0, 28.0, 0], tasks: [pick_23, drop_4, pick_33, drop_8]}
  - {id: r25, spec: diffbot, start: [5.0, 30.0, 0], tasks: [pick_12, drop_3]}
  - {id: r26, spec: diffbot, start: [55.0, 8.0, 180], tasks: [pick_7, drop_4, pick_20, drop_3]}
  - {id: r27, spec: diffbot, start: [55.0, 10.0, 180], tasks: [pick_8, drop_5]}
  - {id: r28, spec: diffbot, start: [55.0, 12.0, 180], tasks: [pick_17, drop_9, pick_56, drop_10]}
  - {id: r29, spec: diffbot, start: [55.0, 14.0, 180], tasks: [pick_6, drop_2, pick_34, drop_3]}
  - {id: r30, spec: diffbot, start: [55.0, 16.0, 180], tasks: [pick_13, pick_31, drop_3]}
  - {id: r31, spec: diffbot, start: [55.0, 18.0, 180], tasks: [pick_16, pick_30, drop_7]}
  - {id: r32, spec: diffbot, start: [55.0, 20.0, 180], tasks: [pick_30, drop_9]}
  - {id: r33, spec: diffbot, start: [55.0, 22.0, 180], tasks: [pick_1, drop_4]}
  - {id: r34, spec: diffbot, start: [55.0, 24.0, 180], tasks: [pick_28, pick_39, drop_9]}
  - {id: r35, spec: diffbot, start: [55.0, 26.0, 180], tasks: [pick_9, drop_2]}
  - {id: r36, spec: diffbot, start: [55.0, 28.0, 180], tasks: [pick_21, drop_2, pick_8, drop_7]}
  - {id: r37, spec: diffbot, start: [55.0, 30.0, 180], tasks: [pick_25, drop_5, pick_34, drop_7]}
  - {id: r38, spec: diffbot, start: [55.0, 32.0, 180], tasks: [pick_8, pick_9, drop_4]}
  - {id: r39, spec: diffbot, start: [57.5, 8.0, 180], tasks: [pick_6, drop_4]}
  - {id: r40, spec: diffbot, start: [57.5, 10.0, 180], tasks: [pick_55, pick_60, drop_9]}
  - {id: r41, spec: diffbot, start: [57.5, 12.0, 180], tasks: [pick_48, drop_5]}
  - {id: r42, spec: diffbot, start: [57.5, 14.0, 180], tasks: [pick_28, drop_10]}
  - {id: r43, spec: diffbot, start: [57.5, 16.0, 180], tasks: [pick_52, pick_47, drop_7]}
  - {id: r44, spec: diffbot, start: [57.5, 18.0, 180], tasks: [pick_17, drop_3]}
  - {id: r45, spec: diffbot, start: [57.5, 20.0, 180], tasks: [pick_55, drop_3, pick_48, drop_9]}
  - {id: r46, spec: diffbot, start: [57.5, 22.0, 180], tasks: [pick_44, pick_59, drop_8]}
  - {id: r47, spec: diffbot, start: [57.5, 24.0, 180], tasks: [pick_47, drop_3]}
  - {id: r48, spec: diffbot, start: [57.5, 26.0, 180], tasks: [pick_46, drop_10, pick_11, drop_1]}
  - {id: r49, spec: diffbot, start: [57.5, 28.0, 180], tasks: [pick_43, pick_6, drop_10]}
  - {id: r50, spec: diffbot, start: [57.5, 30.0, 180], tasks: [pick_7, drop_1, pick_51, drop_5]}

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
  max_time: 600
  on_done: leave               # robots that are done head off the floor: drop stations are shared

planner:
  global: astar-improved
  local: apf-improved-sa-vtp
