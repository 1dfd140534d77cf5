# Three local planners x two fleet sizes x four seeds on warehouse_shift: 24 short episodes
# on the planar backend (a few minutes on two cores). Run it with
#   aisle sweep docs/examples/planners-by-fleet-size.yaml --out sweeps/planners
# or on Ray with --ray; docs/sweeps.md shows the numbers this machine gave.
name: planners-by-fleet-size
scenarios: [warehouse_shift]
seeds: {from: 0, count: 4}
grid:
  planner.local: [apf-improved-sa-vtp, apf-improved, dwa]
  fleet.count: [10, 20]
episode: {max_time: 40, log: fleet, backend: planar}
