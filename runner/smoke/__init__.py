"""Smoke runs for CI: every scenario briefly on the sweep's worker pool, checked against pass
criteria, reported as one line each and as JUnit XML.

plan.py picks each scenario's short limit, criteria.py reads the thresholds file,
verdict.py judges a row, junit.py writes the report, and engine.py runs the episodes.
"""
