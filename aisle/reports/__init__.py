"""What the command line shows of plans, scenarios and local runs: figures, tables and plots."""
