"""`sa`: our penalty-based simulated annealing (the paper's fifth scheme, for simulannealbnd).

Neighbours (Corana et al. 1987): a sweep visits i = 1..n and moves y_i by U(-1, 1) * step_i * (hi_i - lo_i);
with probability `block` the same shift moves the whole run y_i..y_j (j uniform in i..n), so a stretch of
path can cross a hill in one move. After `cycles` sweeps each step_i widens when more than 60 % of its
moves were accepted and narrows below 40 %, so the steps follow the temperature.
Energy: f(y) / f(x0) + w * (sum of bound violations / width + sum of keep-out violations max(0, c) / mean
width). Bounds are never clipped; the penalty weight w grows by `growth` per stage, so late points are
feasible, and the best point is ranked (violation, f): only feasible points can be the result.
Schedule: stage k (`adjust` step adaptations) runs at T = t0 * cooling^k (Table 1: 0.95^k); t0, cooling,
step and block are tuned on held-out terrains only (bench/tuning.py, solvers/README.md).
Stop (Table 1): the stage-end energy changed by less than `ftol` (normalized) over `patience` stages.
Then a zero-temperature quench from the best point (until every step < xtol box widths), and a reheat
from the best point while the budget (3000 N) lasts; each anneal stops early to leave `reserve` of the
budget to its quench, and what the last quench leaves goes to quenches from the best point with fresh
steps. The budget ends every run; success means the last anneal settled and its quench reached xtol,
and the message says which phase the budget cut. Seeded: the same seed gives the same run.
Where the harness's compiled counted objective covers the problem (no constraints; the seed and exact
vehicle models) the run is compiled (_annealing_compiled.py, numba's generator); elsewhere it runs here.
"""
import numpy as np

from roverbench.solvers.penalty import constraints_of
from roverbench.solvers.plugin import BudgetExhausted, Plugin, SolverError, SolverResult

DEFAULTS = {"t0": 0.1, "cooling": 0.95, "step": 0.1, "cycles": 3, "adjust": 2, "ftol": 1e-4, "patience": 4,
            "penalty": 1.0, "growth": 1.1, "quench": True, "xtol": 1e-6, "reserve": 0.05, "block": 0.7}


MAX_WEIGHT = 1e12      # the penalty weight stops growing here (it only has to dominate f / f(x0) ~ 1)


class _Anneal:
    """One run's state: current point, best point (feasible first), steps, penalty weight, evaluations spent."""

    def __init__(self, objective, options, seed):
        self.objective, self.options = objective, options
        self.constraints = constraints_of(objective)
        self.rng = np.random.default_rng(seed)
        self.lo, self.hi = objective.bounds
        self.width = self.hi - self.lo
        self.lo_max, self.hi_min = self.lo.max(), self.hi.min()
        self.x = objective.x0.copy()
        self.fx, self.excess = objective.f(self.x), self.violation(self.x)
        self.scale = abs(self.fx) or 1.0
        self.best, self.best_key = (self.x.copy(), self.fx), (self.excess, self.fx)
        self.steps = np.full(objective.n, options["step"])
        self.weight = options["penalty"]
        self.evals, self.stages = 1, 0

    def violation(self, y):
        """What the penalty weighs: bound violations per width, plus keep-out violations (c > 0) per mean width."""
        total = 0.0
        if not (self.lo_max <= y.min() and y.max() <= self.hi_min):     # inside the box: none (fast path)
            total = (np.maximum(0.0, np.maximum(self.lo - y, y - self.hi)) / self.width).sum()
        if self.constraints is not None:
            total += np.maximum(self.constraints.c(y), 0.0).sum() / self.width.mean()
        return total

    def energy(self, value, excess):
        return value / self.scale + self.weight * excess

    def sweep(self, temperature, accepted):
        """One pass over the coordinates with Metropolis acceptance (greedy at temperature 0)."""
        current = self.energy(self.fx, self.excess)
        for i in range(self.objective.n):
            last = self.rng.integers(i, self.objective.n) + 1 if self.rng.random() < self.options["block"] else i + 1
            candidate = self.x.copy()
            candidate[i:last] += self.rng.uniform(-1.0, 1.0) * self.steps[i] * self.width[i:last]
            value = self.objective.f(candidate)
            self.evals += 1
            excess = self.violation(candidate)
            trial = self.energy(value, excess)
            if trial <= current or (temperature > 0 and self.rng.random() < np.exp((current - trial) / temperature)):
                self.x, self.fx, self.excess, current = candidate, value, excess, trial
                accepted[i] += 1
                if (excess, value) < self.best_key:     # feasible (excess 0) points first, then the least violating
                    self.best, self.best_key = (candidate.copy(), value), (excess, value)
        return current

    def stage(self, temperature):
        """`adjust` rounds of `cycles` sweeps, each round followed by Corana's step adaptation."""
        for _ in range(self.options["adjust"]):
            accepted = np.zeros(self.objective.n)
            for _ in range(self.options["cycles"]):
                current = self.sweep(temperature, accepted)
            ratio = accepted / self.options["cycles"]
            grow, shrink = 1.0 + 2.0 * (ratio - 0.6) / 0.4, 1.0 + 2.0 * (0.4 - ratio) / 0.4
            steps = np.where(ratio > 0.6, self.steps * grow, np.where(ratio < 0.4, self.steps / shrink, self.steps))
            self.steps = np.clip(steps, 1e-12, 1.0)
        self.stages += 1
        return current

    def restart_from_best(self):
        self.x, self.fx, self.excess = self.best[0].copy(), self.best[1], self.best_key[0]
        self.steps[:] = self.options["step"]


def _anneal(run, options, stop_at):
    """Cool from t0 until the stage-end energy settles (True) or the next stage would pass `stop_at` (False)."""
    temperature, history = options["t0"], []
    stage_cost = options["adjust"] * options["cycles"] * run.objective.n
    while run.evals + stage_cost <= stop_at:
        history.append(run.stage(temperature))
        recent = history[-options["patience"] - 1:]
        if len(recent) > options["patience"] and max(recent) - min(recent) <= options["ftol"]:
            return True
        temperature *= options["cooling"]
        run.weight = min(run.weight * options["growth"], MAX_WEIGHT)
    return False


def _quench(run, options):
    """Zero-temperature stages from the best point until every step is below xtol."""
    run.x, run.fx, run.excess = run.best[0].copy(), run.best[1], run.best_key[0]
    while run.steps.max() > options["xtol"]:
        run.stage(0.0)


def _solve(objective, options, seed):
    handle = objective.compiled() if hasattr(objective, "compiled") else None
    stop_at = objective.max_evals - int(options["reserve"] * objective.max_evals) if options["quench"] else np.inf
    if handle is not None:
        return _compiled(handle, objective, options, seed, stop_at)
    run = _Anneal(objective, options, seed)
    anneals = settled = requenches = 0
    last_settled = False
    try:
        while True:
            anneals, first, cut = anneals + 1, run.stages, "anneal"
            last_settled = _anneal(run, options, stop_at)
            settled, stages = settled + last_settled, run.stages - first
            if options["quench"]:
                cut = "quench"
                _quench(run, options)
            if run.evals >= stop_at:
                break
            run.restart_from_best()
        cut = "requench"
        while True:             # the rest of the reserve: quenches from the best point with fresh steps
            requenches += 1
            run.restart_from_best()
            _quench(run, options)
    except BudgetExhausted:
        if cut == "anneal":
            stages = run.stages - first + 1         # the stage it was in
    message = _ending(anneals, settled, last_settled, stages, cut, requenches)
    return SolverResult(*run.best, cut == "requench" and last_settled, message, run.stages)


def _compiled(handle, objective, options, seed, stop_at):
    """The same run, compiled on the harness's handle (numba, imported here: listing the plugins does not)."""
    from roverbench.solvers.builtin import _annealing_compiled

    y, value, counts, nit = _annealing_compiled.solve(handle, objective, options, seed, MAX_WEIGHT, stop_at)
    anneals, settled, last_settled, stages, cut, requenches = counts
    if not anneals:
        raise BudgetExhausted("the budget refused the start point")
    phase = _annealing_compiled.PHASES[cut]
    message = _ending(anneals, settled, bool(last_settled), stages, phase, requenches)
    return SolverResult(y, value, phase == "requench" and bool(last_settled), message, nit)


def _ending(anneals, settled, last_settled, stages, cut, requenches):
    """How the run ended, in words: the budget ends every run; which phase did it cut?"""
    done = f"{anneals} anneals, {settled} settled below ftol; "
    if cut == "anneal":
        return done + f"the budget cut anneal {anneals} of {anneals} in its stage {stages}"
    how = "settled below ftol" if last_settled else "was stopped by the budget (at the reserve kept for its quench)"
    return done + f"anneal {anneals} of {anneals} {how} after {stages} stages; " + (
        "the budget cut its quench" if cut == "quench" else
        f"its quench reached xtol; the budget cut re-quench {requenches} from the best point")


def _check(options):
    if not (options["t0"] > 0 and 0 < options["cooling"] < 1 and 0 < options["step"] <= 1):
        raise SolverError("sa needs t0 > 0, 0 < cooling < 1 and 0 < step <= 1")
    if min(options["cycles"], options["adjust"], options["patience"]) < 1 or options["growth"] < 1:
        raise SolverError("sa needs cycles, adjust, patience >= 1 and growth >= 1")
    if not (0 <= options["reserve"] < 1 and 0 < options["xtol"] < options["step"]):
        raise SolverError("sa needs 0 <= reserve < 1 and 0 < xtol < step")
    return {}


PLUGINS = [Plugin("sa", "roverbench", _solve, uses_gradient=False, handles_bounds=True, handles_constraints=True,
                  stochastic=True, options=DEFAULTS, version="3", evals_per_n=3000, specialize=_check,
                  doc="paper: simulannealbnd -> ours, penalty-based annealing, T = t0 * 0.95^k")]
