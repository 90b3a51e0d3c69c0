"""Solver plugins: every module here that defines PLUGINS, plus entry points in group "roverbench.solvers"."""
from roverbench.solvers.plugin import BudgetExhausted, Objective, Plugin, ReferencePath, SolverError, SolverResult
from roverbench.solvers.registry import ENTRY_POINT_GROUP, available, canonical_name, lookup, origin, refresh, resolve

__all__ = ["BudgetExhausted", "ENTRY_POINT_GROUP", "Objective", "Plugin", "ReferencePath", "SolverError",
           "SolverResult", "available", "canonical_name", "lookup", "origin", "refresh", "resolve"]
