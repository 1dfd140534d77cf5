"""Sweeps: many episodes of scenarios x grid points x seeds on a pool of worker processes.

spec.py reads and checks the sweep file, episodes.py expands it into episodes with stable
ids, worker.py runs one episode into one row, pool.py keeps the worker processes busy,
journal.py and results.py keep the rows, and engine.py ties them together.
"""
