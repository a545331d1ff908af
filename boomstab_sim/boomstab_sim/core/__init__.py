"""Plant core: parameters, right-hand side, integrator, plant, sensors, scenarios, metrics."""
