"""`nlopt:ALGORITHM`: every NLopt algorithm through one plugin, Table 1's stops mapped onto NLopt's.

maxeval = the budget (Max Fcn Evals), xtol_rel = 1e-10 (Step Tol); NLopt has no gradient-norm test, so
Optim Tol becomes a relative change of f, ftol_rel (default 1e-10: on a ~500 s objective the 1e-4 s
changes the paper's 1e-4 gradient test allows). MLSL and AUGLAG run the `local` algorithm inside.
Those are local stops: a global algorithm (GN_, GD_, G_MLSL) gets none, so the budget ends it (with
ftol_rel, DIRECT-L stopped at 1237-2303 of 3000 evaluations); MLSL's local searches keep them.
"""
import nlopt
import numpy as np

from .plugin import Plugin, SolverError, SolverResult

PREFIXES = ("LD_", "LN_", "GN_", "GD_", "G_MLSL", "AUGLAG")
STOCHASTIC = ("CRS", "ISRES", "ESCH", "MLSL", "RAND", "PRAXIS")
DETERMINISTIC = ("_LDS",)      # MLSL on a low-discrepancy sequence ignores the seed
NEEDS_LOCAL = ("MLSL", "AUGLAG")
GLOBAL = ("GN_", "GD_", "G_MLSL")
RESULTS = {1: "success", 2: "stopval reached", 3: "ftol reached", 4: "xtol reached",
           5: "maxeval reached", 6: "maxtime reached"}
LIMITS = (5, 6)
DEFAULTS = {"algorithm": "LD_SLSQP", "local": "LD_LBFGS", "ftol_rel": 1e-10, "xtol_rel": 1e-10, "population": 0}


def _algorithm(name):
    if not name.startswith(PREFIXES) or not isinstance(getattr(nlopt, name, None), int):
        raise SolverError(f"unknown NLopt algorithm {name!r} (e.g. LD_MMA, LN_BOBYQA, GN_ISRES, G_MLSL_LDS)")
    return getattr(nlopt, name)


def _uses_gradient(options):
    name = options["algorithm"]
    if any(tag in name for tag in NEEDS_LOCAL) and not name.startswith(("LD_", "GD_")):
        return options["local"].startswith("LD_")
    return name.startswith(("LD_", "GD_"))


def _specialize(options):
    _algorithm(options["algorithm"])
    _algorithm(options["local"])
    return {"uses_gradient": _uses_gradient(options),
            "stochastic": any(tag in options["algorithm"] for tag in STOCHASTIC)
            and not options["algorithm"].endswith(DETERMINISTIC)}


def _configure(opt, objective, options, algorithm):
    """The bounds, and Table 1's stops unless the algorithm is global (the budget, maxeval, ends it)."""
    lo, hi = objective.bounds
    opt.set_lower_bounds(lo)
    opt.set_upper_bounds(hi)
    if not algorithm.startswith(GLOBAL):
        opt.set_ftol_rel(options["ftol_rel"])
        opt.set_xtol_rel(options["xtol_rel"])


def _solve(objective, options, seed):
    gradient = _uses_gradient(options)
    opt = nlopt.opt(_algorithm(options["algorithm"]), objective.n)
    _configure(opt, objective, options, options["algorithm"])
    opt.set_maxeval(objective.max_evals)
    if options["population"] > 0:
        opt.set_population(options["population"])
    if any(tag in options["algorithm"] for tag in NEEDS_LOCAL):
        local = nlopt.opt(_algorithm(options["local"]), objective.n)
        _configure(local, objective, options, options["local"])
        opt.set_local_optimizer(local)
    best, raised = [None, np.inf], []

    def callback(x, grad):
        try:
            if grad.size > 0:
                value, grad[:] = objective.fg(x) if gradient else (objective.f(x), 0.0)
            else:
                value = objective.f(x)
        except Exception as exc:  # NLopt must be stopped cleanly; re-raised below
            raised.append(exc)
            opt.force_stop()
            return best[1] if np.isfinite(best[1]) else 0.0
        if value < best[1]:
            best[:] = [np.array(x, copy=True), value]
        return value

    opt.set_min_objective(callback)
    nlopt.srand(seed)
    try:
        x = opt.optimize(objective.x0.copy())
        code, value = opt.last_optimize_result(), opt.last_optimum_value()
        message = RESULTS.get(code, f"result {code}")
    except Exception as exc:  # after force_stop NLopt raises ForcedStop, or RuntimeError from inside MLSL
        if raised:
            raise raised[0] from None
        if not isinstance(exc, nlopt.RoundoffLimited) or best[0] is None:
            raise
        x, value, code, message = best[0], best[1], -4, "roundoff limited: best point returned"
    if raised:
        raise raised[0]
    converged = code > 0 and code not in LIMITS          # a limit reached is a stop, not a success
    return SolverResult(x, float(value), converged, f"NLopt {options['algorithm']}: {message}",
                        int(opt.get_numevals()))


PLUGINS = [Plugin("nlopt", "nlopt", _solve, uses_gradient=True, handles_bounds=True, options=DEFAULTS,
                  version=f"2/nlopt-{nlopt.__version__}", selector="algorithm", specialize=_specialize,
                  doc="any NLopt algorithm: nlopt:LD_MMA, nlopt:LN_BOBYQA, nlopt:G_MLSL_LDS[local=LD_LBFGS]")]
