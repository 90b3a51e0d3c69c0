"""The plugin conformance suite, public so a plugin author runs the checks the project runs on its own.

    from roverbench.testing import check_plugin
    check_plugin("my-solver")          # or a Plugin object; raises PluginCheckError listing what failed

Each check solves small seeded problems through the harness (the counted objective, its budget and its
status rule) and looks only at what the harness observed.
"""
from dataclasses import dataclass

import numpy as np

from roverbench import problems, solvers
from roverbench.bench.cell.solve import solve_one
from roverbench.bench.cell.status import slack
from roverbench.problems import free

TINY, SMALL, GENEROUS = 10, 90, 3000


class PluginCheckError(AssertionError):
    """One or more conformance checks failed; the message lists each."""


@dataclass(frozen=True)
class Check:
    """One check's name, whether it passed, and what was seen."""
    name: str
    passed: bool
    detail: str


def _problem():
    return problems.make("gaussian", n=3, m=200, seed=0)


def _solve(spec, plugin, problem, **kwargs):
    """solve_one in the formulation the plugin answers (a planner's is the free one)."""
    return solve_one(problem, spec, formulation=plugin.formulation, **kwargs)


def _straight_time(plugin, problem):
    """The straight path's time in the plugin's formulation."""
    if plugin.formulation == "free":
        return free.evaluate(problem, free.straight_path(problem))["mission_time"]
    return problem.straight_time


def _spent(out, plugin):
    """What a solve spent in the budget's unit, which never passes the budget: values for a waypoint solver, the
    charged segment samples for a planner."""
    return out.charged if plugin.formulation == "free" else out.nfev


def _counting(spec, plugin, problem):
    out = _solve(spec, plugin, problem, seed=7, budget=SMALL)
    best = [t for *_, t in out.trace]
    spent = _spent(out, plugin)
    ok = (0 < spent <= SMALL and out.ngev <= SMALL and bool(best) and best[0] == _straight_time(plugin, problem)
          and all(np.diff(best) < 0) and out.status != "error")
    return ok, f"status {out.status}, spent {spent:g}, ngev {out.ngev} of {SMALL}: {out.message[:120]}"


def _tiny_budget(spec, plugin, problem):
    out = _solve(spec, plugin, problem, seed=3, budget=TINY)
    spent = _spent(out, plugin)
    near = TINY - spent < slack(problem.n, TINY)
    ok = spent <= TINY and out.status in ("converged", "budget") and (out.status == "budget" or not near)
    return ok, f"status {out.status} after {spent:g} of {TINY} evaluations: {out.message[:120]}"


def _generous_budget(spec, plugin, problem):
    out = _solve(spec, plugin, problem, seed=1, budget=GENEROUS)
    straight = _straight_time(plugin, problem)
    ok = out.status in ("converged", "budget") and out.evaluation["mission_time"] <= straight
    return ok, (f"status {out.status}, {out.evaluation.get('mission_time', float('nan')):.3f} s against the "
                f"straight line's {straight:.3f} s after {out.nfev} evaluations")


def _bounds(spec, plugin, problem):
    if not plugin.handles_bounds:
        return True, "the plugin does not claim to handle bounds"
    out = _solve(spec, plugin, problem, seed=5, budget=SMALL)
    return out.evaluation.get("bound_violation") == 0.0, f"bound violation {out.evaluation.get('bound_violation')}"


def _determinism(spec, plugin, problem):
    first, again = (_solve(spec, plugin, problem, seed=11, budget=SMALL) for _ in range(2))
    return first.y == again.y and first.nfev == again.nfev, f"nfev {first.nfev} then {again.nfev}"


def _finite_points(spec, plugin, problem):
    out = _solve(spec, plugin, problem, seed=2, budget=SMALL)
    return "bad point" not in out.message, "asked for a non-finite point" if "bad point" in out.message else "none"


def _status_honesty(spec, plugin, problem):
    out = _solve(spec, plugin, problem, seed=3, budget=TINY)
    lied = out.exhausted and out.plugin_success is True
    return not lied, (f"plugin caught the budget's stop after {out.nfev} of {TINY} evaluations and reported "
                      f"success" if lied else f"plugin_success {out.plugin_success} with status {out.status}")


CHECKS = (("counting", _counting), ("tiny budget", _tiny_budget), ("generous budget", _generous_budget),
          ("bounds", _bounds), ("seeds and determinism", _determinism), ("finite points", _finite_points),
          ("status honesty", _status_honesty))


def _missing_library(spec, plugin, problem):
    """A SolverError of one line when the plugin's solve cannot import a library it needs (an optional extra)."""
    out = _solve(spec, plugin, problem, seed=0, budget=TINY)
    if out.raised is not None and issubclass(out.raised, ImportError):
        raise solvers.SolverError(f"{plugin.name}: {out.message}")


def run_checks(plugin_or_name):
    """Every check's result (never raises for a failing plugin; a bad name, or a library the plugin needs missing,
    raises SolverError)."""
    plugin, _ = solvers.resolve(plugin_or_name)
    problem = _problem()
    _missing_library(plugin_or_name, plugin, problem)
    results = []
    for name, check in CHECKS:
        try:
            passed, detail = check(plugin_or_name, plugin, problem)
        except Exception as exc:  # the harness itself failing on this plugin is a failed check
            passed, detail = False, f"{type(exc).__name__}: {exc}"
        results.append(Check(name, bool(passed), detail))
    return results


@dataclass(frozen=True)
class Timing:
    """A plugin's time per charged evaluation at a realistic size, and what a whole budget would take."""
    n: int
    m: int
    charged: float          # charged evaluations of the timed solve
    seconds: float          # its solve time
    budget: int             # the whole budget projected
    timeout: float | None   # the grid's per-cell limit, if known

    @property
    def per_evaluation(self):
        return self.seconds / max(self.charged, 1.0)

    @property
    def projected(self):
        return self.per_evaluation * self.budget

    @property
    def too_slow(self):
        return self.timeout is not None and self.projected > self.timeout


def time_plugin(plugin_or_name, n, m=1000, budget=None, timeout=None, sample=None):
    """Time one solve of the default gaussian map at n waypoints and m samples with `sample` charged evaluations
    (default: a tenth of the budget, at least 50), and project the whole `budget` (default the plugin's)."""
    plugin, _ = solvers.resolve(plugin_or_name)
    problem = problems.make("gaussian", n=n, m=m, seed=0)
    budget = plugin.default_budget(n) if budget is None else budget
    _solve(plugin_or_name, plugin, problem, seed=0, budget=min(budget, 20))     # compiled before the clock
    out = _solve(plugin_or_name, plugin, problem, seed=0, budget=sample or max(50, budget // 10))
    return Timing(n, m, float(out.charged), min(out.wall_time, out.cpu_time), budget, timeout)


def check_plugin(plugin_or_name):
    """Run the conformance checks; raise PluginCheckError naming each failed one, else return the results."""
    results = run_checks(plugin_or_name)
    failed = [r for r in results if not r.passed]
    if failed:
        raise PluginCheckError("; ".join(f"{r.name}: {r.detail}" for r in failed))
    return results
