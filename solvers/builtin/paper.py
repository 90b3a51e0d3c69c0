"""Four of the paper's five schemes (Table 1 settings) on scipy; the fifth, `sa`, is in annealing.py.

`active-set` is L-BFGS-B. MATLAB's fmincon active-set is an SQP whose QP is solved by an active-set
method; scipy's only such code (Kraft's SLSQP, also NLopt's LD_SLSQP) is already `sqp`, so reusing
it would run one algorithm twice. L-BFGS-B (Byrd, Lu, Nocedal, Zhu 1995) is the library method whose
defining step is active-set identification: the generalized Cauchy point fixes the active bounds and
a quasi-Newton subspace step moves the free variables, the same "treat active inequalities as
equalities" idea the paper describes, and for this bounds-only problem it is exact.
With keep-out zones `sqp` and `interior-point` take the constraints natively; the other two go through penalty rounds.
"""
from roverbench.solvers.builtin.minimize import SCIPY_VERSION, minimize_solver, nonlinear_constraints, slsqp_constraints
from roverbench.solvers.penalty import constraints_of
from roverbench.solvers.plugin import Plugin

TABLE1 = {"maxiter": 500, "gtol": 1e-4, "xtol": 1e-10}   # Max Iters, Optim Tol, Step Tol
VERSION = f"1/{SCIPY_VERSION}"
BARRIER = 1e-6      # s: trust-constr's first barrier parameter with keep-out constraints (default 0.1; why: README)


def _bfgs():
    """trust-constr's quasi-Newton Hessian: a fresh scipy BFGS update per solve."""
    from scipy.optimize import BFGS

    return BFGS()


def _interior_point(options, objective):
    """Table 1, and the first barrier parameter BARRIER when the problem has keep-out constraints."""
    settings = {"maxiter": options["maxiter"], "gtol": options["gtol"], "xtol": options["xtol"]}
    if constraints_of(objective) is not None:
        settings["initial_barrier_parameter"] = BARRIER
    return settings


def _sqp(options, objective):
    return {"maxiter": options["maxiter"], "ftol": options["ftol"]}


def _active_set(options, objective):
    return {"maxiter": options["maxiter"], "maxfun": objective.max_evals, "gtol": options["gtol"]}


def _quasi_newton(options, objective):
    return {"maxiter": options["maxiter"], "gtol": options["gtol"], "xrtol": options["xtol"]}


PLUGINS = [
    Plugin("interior-point", "scipy", minimize_solver("trust-constr", gradient=True, bounds=True,
                                                      settings=_interior_point, hess=_bfgs,
                                                      constraints=nonlinear_constraints),
           uses_gradient=True, handles_bounds=True, handles_constraints=True, options=dict(TABLE1), version=VERSION,
           doc="paper: fmincon interior-point -> trust-constr (barrier path), BFGS Hessian"),
    Plugin("sqp", "scipy", minimize_solver("SLSQP", gradient=True, bounds=True, settings=_sqp,
                                           constraints=slsqp_constraints),
           uses_gradient=True, handles_bounds=True, handles_constraints=True, options={"maxiter": 500, "ftol": 1e-10},
           version=VERSION,
           doc="paper: fmincon sqp -> SLSQP (ftol: SLSQP has no gradient-norm test)"),
    Plugin("active-set", "scipy", minimize_solver("L-BFGS-B", gradient=True, bounds=True, settings=_active_set),
           uses_gradient=True, handles_bounds=True, options={"maxiter": 500, "gtol": 1e-4}, version=VERSION,
           doc="paper: fmincon active-set -> L-BFGS-B, the bound active-set quasi-Newton method"),
    Plugin("quasi-newton", "scipy", minimize_solver("BFGS", gradient=True, bounds=False, settings=_quasi_newton),
           uses_gradient=True, handles_bounds=False, options=dict(TABLE1), version=VERSION,
           doc="paper: fminunc BFGS, unconstrained (bounds not enforced; violation reported)"),
]
