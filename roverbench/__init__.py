"""roverbench: the minimum-time rover path benchmark; the public API of its problems, solvers and reports."""
import importlib

__version__ = "0.1.0"

_API = {"problems": ("Problem", "ProblemError", "Terrain", "from_file", "make", "register_source", "sources"),
        "solvers": ("BudgetExhausted", "Objective", "Plugin", "SolverError", "SolverResult")}
_HOME = {name: package for package, names in _API.items() for name in names}
_SUBPACKAGES = ("problems", "solvers", "bench", "reports")

__all__ = sorted([*_HOME, "__version__"])


def __getattr__(name):
    """The public API and the subpackages, imported on first use (so `roverbench --version` imports nothing)."""
    if name in _SUBPACKAGES:
        return importlib.import_module(f"roverbench.{name}")
    if name not in _HOME:
        raise AttributeError(f"module 'roverbench' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"roverbench.{_HOME[name]}"), name)
    globals()[name] = value
    return value
