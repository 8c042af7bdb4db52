"""Room-level semantic map: directed B-hypergraph of spaces and doors, and its planner."""
