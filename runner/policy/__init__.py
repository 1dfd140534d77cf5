"""The planner stack as a policy over the fleet environment: routes, local planners, rules."""
