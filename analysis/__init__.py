"""Metrics, tables and plots from episode logs."""
