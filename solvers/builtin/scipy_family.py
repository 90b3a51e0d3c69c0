"""The wider scipy family: local methods with library defaults, and scipy's global optimizers.

Derivative-free local methods start with a step of `step` times the bound width (scipy's defaults are
absolute: COBYLA's 1 m or Nelder-Mead's 5 % of |y| would say nothing about the method here).
Every evaluation and iteration cap is the budget (an iteration costs at least one evaluation), so a
local method stops at its own convergence test or the budget. The global methods' library stops are
off (DE's tol, DIRECT's vol_tol and len_tol) or set past the budget (DE's generations, dual_annealing's
maxiter), so the budget ends them (DE's last generation ends where the budget does).
COBYLA and COBYQA take keep-out constraints natively; the others go through the penalty rounds (penalty.py).
"""
import math

import numpy as np

from roverbench.solvers.builtin.minimize import SCIPY_VERSION, minimize_solver, nonlinear_constraints, scipy_result
from roverbench.solvers.plugin import Plugin

VERSION = f"1/{SCIPY_VERSION}"
BUDGET_CAPPED = f"2/{SCIPY_VERSION}"     # revision 2: every library cap set to the budget


def _budget(*keys):
    return lambda options, objective: dict.fromkeys(keys, objective.max_evals)


def _nelder_mead(options, objective):
    lo, hi = objective.bounds
    simplex = np.vstack([objective.x0, objective.x0 + options["step"] * np.diag(hi - lo) * _inward(objective)])
    return {"maxfev": objective.max_evals, "initial_simplex": np.clip(simplex, lo, hi)}


def _inward(objective):
    """+1 where a step up stays nearer the middle of the box, else -1 (the initial simplex stays inside)."""
    lo, hi = objective.bounds
    return np.where(objective.x0 <= 0.5 * (lo + hi), 1.0, -1.0)


def _cobyla(options, objective):
    width = float(np.mean(objective.bounds[1] - objective.bounds[0]))
    return {"maxiter": objective.max_evals, "rhobeg": options["step"] * width}


def _cobyqa(options, objective):
    width = float(np.mean(objective.bounds[1] - objective.bounds[0]))
    return {"maxfev": objective.max_evals, "maxiter": objective.max_evals, "initial_tr_radius": options["step"] * width}


def _local(name, method, settings, *, gradient, options=None, doc, version=VERSION, constraints=None):
    return Plugin(name, "scipy", minimize_solver(method, gradient=gradient, bounds=True, settings=settings,
                                                 constraints=constraints),
                  uses_gradient=gradient, handles_bounds=True, handles_constraints=constraints is not None,
                  options=options or {}, version=version, doc=doc)


def _dual_annealing(objective, options, seed):
    from scipy.optimize import Bounds, dual_annealing

    lo, hi = objective.bounds
    return scipy_result(dual_annealing(objective.f, Bounds(lo, hi), x0=objective.x0, maxfun=objective.max_evals,
                                       maxiter=objective.max_evals, rng=np.random.default_rng(seed),
                                       no_local_search=options["no_local_search"],
                                       initial_temp=options["initial_temp"], visit=options["visit"],
                                       accept=options["accept"], restart_temp_ratio=options["restart_temp_ratio"]))


def _differential_evolution(objective, options, seed):
    from scipy.optimize import Bounds, differential_evolution

    lo, hi = objective.bounds
    population = options["popsize"] * objective.n
    generations = math.ceil(objective.max_evals / population) - 1   # the budget runs out in the last one
    return scipy_result(differential_evolution(objective.f, Bounds(lo, hi), x0=objective.x0, maxiter=generations,
                                               popsize=options["popsize"], polish=options["polish"], tol=0, atol=0,
                                               mutation=_mutation(options["mutation"]),
                                               recombination=options["recombination"],
                                               rng=np.random.default_rng(seed)))


def _mutation(text):
    """DE's mutation factor: "0.8" a constant, "0.5-1" dithered between the two (scipy's default)."""
    low, dash, high = text.partition("-")
    try:
        return (float(low), float(high)) if dash else float(low)
    except ValueError:
        raise ValueError(f"mutation must be a number or a range LOW-HIGH, got {text!r}") from None


def _direct(objective, options, seed):
    from scipy.optimize import Bounds, direct

    lo, hi = objective.bounds
    return scipy_result(direct(objective.f, Bounds(lo, hi), maxfun=objective.max_evals, maxiter=objective.max_evals,
                               vol_tol=0.0, len_tol=0.0, locally_biased=options["locally_biased"]))


def _global(name, solve, options, *, stochastic, doc, evals_per_n=500, presets=None):
    return Plugin(name, "scipy", solve, uses_gradient=False, handles_bounds=True, stochastic=stochastic,
                  budget_driven=True, options={**options, **({"preset": "default"} if presets else {})},
                  presets=presets or {}, version=BUDGET_CAPPED, doc=doc, evals_per_n=evals_per_n)


STEP = {"step": 0.1}
# Chosen on held-out terrains by the same protocol as sa's (bench/tuning.py, solvers/README.md "Tuning parity");
# for dual_annealing the protocol kept scipy's defaults (21 of 36 settings tie at every terrain's best).
DUAL_ANNEALING_TUNED = {}
DIFFERENTIAL_EVOLUTION_TUNED = {"mutation": "0.8", "popsize": 5}
PLUGINS = [
    _local("L-BFGS-B", "L-BFGS-B", _budget("maxfun", "maxiter"), gradient=True, version=BUDGET_CAPPED,
           doc="bound-constrained limited-memory BFGS"),
    _local("TNC", "TNC", _budget("maxfun"), gradient=True, doc="truncated Newton with bounds"),
    _local("Nelder-Mead", "Nelder-Mead", _nelder_mead, gradient=False, options=dict(STEP),
           doc="downhill simplex (bounds by clipping), initial edge step * width"),
    _local("Powell", "Powell", _budget("maxfev"), gradient=False, doc="conjugate-direction line searches"),
    _local("COBYLA", "COBYLA", _cobyla, gradient=False, options=dict(STEP), constraints=nonlinear_constraints,
           doc="linear-model trust region"),
    _local("COBYQA", "COBYQA", _cobyqa, gradient=False, options=dict(STEP), version=BUDGET_CAPPED,
           constraints=nonlinear_constraints, doc="quadratic-model trust region"),
    _global("dual_annealing", _dual_annealing, {"no_local_search": False, "initial_temp": 5230.0, "visit": 2.62,
                                                "accept": -5.0, "restart_temp_ratio": 2e-5}, stochastic=True,
            evals_per_n=3000, presets={"tuned": DUAL_ANNEALING_TUNED},
            doc="generalized simulated annealing + local search (the library reference for sa: same 3000 N budget)"),
    _global("differential_evolution", _differential_evolution, {"popsize": 15, "polish": False, "mutation": "0.5-1",
                                                                "recombination": 0.7}, stochastic=True,
            presets={"tuned": DIFFERENTIAL_EVOLUTION_TUNED},
            doc="best1bin DE, generations fitted to the budget, tol off (polish off: it would overrun it)"),
    _global("direct", _direct, {"locally_biased": True}, stochastic=False, doc="DIRECT-L space partitioning"),
]
