"""The shipped solver plugins: the paper's schemes, sa, the scipy and NLopt families, the global
methods and SCP. Each module's PLUGINS list is found by solvers.registry."""
