"""The plant: parameters, geometry, valves, chambers, LuGre friction, equilibria, linearisation."""
