"""Physical models: material laws and cores that enter the dynamic solvers."""
