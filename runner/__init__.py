"""The simulation, the episode loop, logs and the command line."""
