"""The seed paper's experiments rebuilt on Aisle: what `aisle reproduce` runs.

paper.py holds the paper's own figures, global_runs.py the grid-search experiments (Table I
of experiment 1, turn totals over random maps, planning times), local_jobs.py the
local-planner runs as jobs on the sweep's worker pool, and experiments.py runs them all.
"""
