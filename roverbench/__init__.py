"""roverbench: the minimum-time rover path benchmark; the public API of its problems, solvers and reports."""
from roverbench.problems import Problem, ProblemError, Terrain, from_file, make, register_source, sources
from roverbench.solvers import BudgetExhausted, Objective, Plugin, SolverError, SolverResult

__version__ = "0.1.0"

__all__ = ["BudgetExhausted", "Objective", "Plugin", "Problem", "ProblemError", "SolverError", "SolverResult",
           "Terrain", "__version__", "from_file", "make", "register_source", "sources"]
