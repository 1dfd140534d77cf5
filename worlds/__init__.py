"""Scenario worlds: occupancy grids, map files, layouts."""
