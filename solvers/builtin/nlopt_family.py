"""`nlopt:ALGORITHM`: every NLopt algorithm through one plugin, Table 1's stops mapped onto NLopt's.

maxeval = the budget (Max Fcn Evals), xtol_rel = 1e-10 (Step Tol); NLopt has no gradient-norm test, so
Optim Tol becomes a relative change of f, ftol_rel (default 1e-10: on a ~500 s objective the 1e-4 s
changes the paper's 1e-4 gradient test allows). MLSL and AUGLAG run the `local` algorithm inside.
Those are local stops: a global algorithm (GN_, GD_, G_MLSL) gets none, so the budget ends it (with
ftol_rel, DIRECT-L stopped at 1237-2303 of 3000 evaluations); MLSL's local searches keep them.
Keep-out constraints go natively (add_inequality_mconstraint) to the CONSTRAINED algorithms, AUGLAG, and
AUGLAG_EQ with a CONSTRAINED local one; for any other algorithm the registry's penalty mode takes them.
nlopt is imported when an algorithm is named or a solve runs, not when the plugins are listed.
"""
from importlib.metadata import version

import numpy as np

from roverbench.problems.zones.shapes import FEASIBLE_VIOLATION
from roverbench.solvers.penalty import constraints_of
from roverbench.solvers.plugin import Plugin, SolverError, SolverResult

PREFIXES = ("LD_", "LN_", "GN_", "GD_", "G_MLSL", "AUGLAG")
STOCHASTIC = ("CRS", "ISRES", "ESCH", "MLSL", "RAND", "PRAXIS")
DETERMINISTIC = ("_LDS",)      # MLSL on a low-discrepancy sequence ignores the seed
NEEDS_LOCAL = ("MLSL", "AUGLAG")
GLOBAL = ("GN_", "GD_", "G_MLSL")
RESULTS = {1: "success", 2: "stopval reached", 3: "ftol reached", 4: "xtol reached",
           5: "maxeval reached", 6: "maxtime reached"}
LIMITS = (5, 6)
CONSTRAINED = ("LD_SLSQP", "LD_MMA", "LD_CCSAQ", "LN_COBYLA", "GN_ISRES")   # take inequality constraints
CONSTRAINT_TOL = 1e-6      # m: NLopt's tolerance on each keep-out constraint (FEASIBLE_VIOLATION / 1000)
DEFAULTS = {"algorithm": "LD_SLSQP", "local": "LD_LBFGS", "ftol_rel": 1e-10, "xtol_rel": 1e-10, "population": 0}


def _algorithm(name):
    import nlopt

    if not name.startswith(PREFIXES) or not isinstance(getattr(nlopt, name, None), int):
        raise SolverError(f"unknown NLopt algorithm {name!r} (e.g. LD_MMA, LN_BOBYQA, GN_ISRES, G_MLSL_LDS)")
    return getattr(nlopt, name)


def _uses_gradient(options):
    name = options["algorithm"]
    if any(tag in name for tag in NEEDS_LOCAL) and not name.startswith(("LD_", "GD_")):
        return options["local"].startswith("LD_")
    return name.startswith(("LD_", "GD_"))


def _handles_constraints(options):
    """Native keep-out handling: a constrained algorithm, AUGLAG (its Lagrangian takes them), or AUGLAG_EQ
    (which passes inequalities on) with a constrained local algorithm."""
    name = options["algorithm"]
    if "AUGLAG" in name:
        return not name.endswith("_EQ") or options["local"] in CONSTRAINED
    return name in CONSTRAINED


def _specialize(options):
    _algorithm(options["algorithm"])
    _algorithm(options["local"])
    return {"uses_gradient": _uses_gradient(options), "handles_constraints": _handles_constraints(options),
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


class _Callbacks:
    """NLopt's objective and keep-out callbacks on the counted objective: errors kept and NLopt force-stopped
    (it must not unwind through its C code), and the best point (feasible, when there are constraints)."""

    def __init__(self, opt, objective, gradient):
        self.opt, self.objective, self.gradient = opt, objective, gradient
        self.counted = constraints_of(objective)
        self.best, self.last, self.raised = [None, np.inf], [None, np.inf], []

    def _guard(self, evaluate, fallback):
        def call(*args):
            try:
                return evaluate(*args)
            except Exception as exc:  # NLopt must be stopped cleanly; re-raised by _solve
                self.raised.append(exc)
                self.opt.force_stop()
                return fallback()
        return call

    def _keep(self, x, value):
        if value < self.best[1]:
            self.best[:] = [np.array(x, copy=True), value]

    def _value(self, x, grad):
        if grad.size > 0:
            value, grad[:] = self.objective.fg(x) if self.gradient else (self.objective.f(x), 0.0)
        else:
            value = self.objective.f(x)
        if self.counted is None:
            self._keep(x, value)
        else:       # a candidate for the best point once the constraints at x are met (NLopt asks next)
            self.last[:] = [np.array(x, copy=True), value]
        return value

    def _constraints(self, result, x, grad):
        result[:] = self.counted.c(x)
        if grad.size > 0:
            grad[:] = self.counted.jac(x)
        if result.max() <= FEASIBLE_VIOLATION and np.array_equal(self.last[0], x):
            self._keep(*self.last)

    def install(self):
        """Set the objective, and the keep-out constraints when the problem has them."""
        self.opt.set_min_objective(self._guard(self._value, lambda: self.best[1] if np.isfinite(self.best[1]) else 0.0))
        if self.counted is not None:
            self.opt.add_inequality_mconstraint(self._guard(self._constraints, lambda: None),
                                                np.full(self.counted.m, CONSTRAINT_TOL))


def _solve(objective, options, seed):
    import nlopt

    opt = nlopt.opt(_algorithm(options["algorithm"]), objective.n)
    _configure(opt, objective, options, options["algorithm"])
    opt.set_maxeval(objective.max_evals)
    if options["population"] > 0:
        opt.set_population(options["population"])
    if any(tag in options["algorithm"] for tag in NEEDS_LOCAL):
        local = nlopt.opt(_algorithm(options["local"]), objective.n)
        _configure(local, objective, options, options["local"])
        opt.set_local_optimizer(local)
    calls = _Callbacks(opt, objective, _uses_gradient(options))
    calls.install()
    nlopt.srand(seed)
    try:
        x = opt.optimize(objective.x0.copy())
        code, value = opt.last_optimize_result(), opt.last_optimum_value()
        message = RESULTS.get(code, f"result {code}")
    except Exception as exc:  # after force_stop NLopt raises ForcedStop, or RuntimeError from inside MLSL
        if calls.raised:
            raise calls.raised[0] from None
        kept = calls.best if calls.best[0] is not None else calls.last   # the harness judges its feasibility
        if not isinstance(exc, nlopt.RoundoffLimited) or kept[0] is None:
            raise
        x, value, code = *kept, -4
        message = "roundoff limited: " + ("best point returned" if kept is calls.best else
                                          "no point met the constraints, the last one returned")
    if calls.raised:
        raise calls.raised[0]
    converged = code > 0 and code not in LIMITS          # a limit reached is a stop, not a success
    return SolverResult(x, float(value), converged, f"NLopt {options['algorithm']}: {message}",
                        int(opt.get_numevals()))


PLUGINS = [Plugin("nlopt", "nlopt", _solve, uses_gradient=True, handles_bounds=True, handles_constraints=True,
                  options=DEFAULTS, version=f"2/nlopt-{version('nlopt')}", selector="algorithm",
                  specialize=_specialize,
                  doc="any NLopt algorithm: nlopt:LD_MMA, nlopt:LN_BOBYQA, nlopt:G_MLSL_LDS[local=LD_LBFGS]; zones "
                      "native for the constrained algorithms (LD_SLSQP, LD_MMA, AUGLAG, ...), else penalty")]
