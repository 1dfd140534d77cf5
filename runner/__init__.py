"""The simulation, the episode loop, its logs, and loading scenarios with every planner."""
