"""`sa`: our penalty-based simulated annealing (the paper's fifth scheme, for simulannealbnd).

Neighbours (Corana et al. 1987): sweeps move one waypoint at a time, y_i += U(-1, 1) * step_i * (hi_i - lo_i);
after `cycles` sweeps each step_i is widened when more than 60 % of its moves were accepted and narrowed
below 40 %, so steps follow the temperature. Energy: f(y) / f(x0) + w * (sum of bound violations / width);
bounds are never clipped, the weight w grows by `growth` at every stage, so late points are feasible.
Schedule: stage k (`adjust` step adaptations) runs at T = t0 * cooling^k, then restarts from the best point.
Stop (Table 1): the stage-end energy changed by less than `ftol` (normalized) over the last `patience`
stages and lies within ftol of the best, or the budget (3000 N) is spent. Seeded: same seed, same run.
"""
import numpy as np

from .plugin import BudgetExhausted, Plugin, SolverError, SolverResult

DEFAULTS = {"t0": 0.1, "cooling": 0.95, "step": 0.1, "cycles": 3, "adjust": 2, "ftol": 1e-4, "patience": 4,
            "penalty": 1.0, "growth": 1.1, "reset": False, "quench": True, "xtol": 1e-10, "block": 0.0,
            "restarts": 1000}


class _Anneal:
    """State of one annealing run: current point, best feasible point, steps, temperature, penalty weight."""

    def __init__(self, objective, options, seed):
        self.objective, self.options = objective, options
        self.rng = np.random.default_rng(seed)
        self.lo, self.hi = objective.bounds
        self.width = self.hi - self.lo
        self.x = objective.x0.copy()
        self.fx = objective.f(self.x)
        self.scale = abs(self.fx) or 1.0
        self.best = (self.x.copy(), self.fx)
        self.steps = np.full(objective.n, options["step"])
        self.weight = options["penalty"]

    def energy(self, y, value):
        violation = np.maximum(0.0, np.maximum(self.lo - y, y - self.hi)) / self.width
        return value / self.scale + self.weight * violation.sum()

    def sweep(self, temperature, accepted):
        """One pass over the coordinates with Metropolis acceptance."""
        current = self.energy(self.x, self.fx)
        for i in range(self.objective.n):
            candidate = self.x.copy()
            last = self.rng.integers(i, self.objective.n) + 1 if self.rng.random() < self.options["block"] else i + 1
            candidate[i:last] += self.rng.uniform(-1.0, 1.0) * self.steps[i] * self.width[i:last]
            value = self.objective.f(candidate)
            trial = self.energy(candidate, value)
            if trial <= current or (temperature > 0 and self.rng.random() < np.exp((current - trial) / temperature)):
                self.x, self.fx, current = candidate, value, trial
                accepted[i] += 1
                if value < self.best[1] and np.all(candidate >= self.lo) and np.all(candidate <= self.hi):
                    self.best = (candidate.copy(), value)
        return current

    def adapt_steps(self, accepted):
        """Corana's rule: keep each coordinate's acceptance ratio between 0.4 and 0.6."""
        ratio = accepted / self.options["cycles"]
        grow = 1.0 + 2.0 * (ratio - 0.6) / 0.4
        shrink = 1.0 + 2.0 * (0.4 - ratio) / 0.4
        steps = np.where(ratio > 0.6, self.steps * grow, np.where(ratio < 0.4, self.steps / shrink, self.steps))
        self.steps = np.clip(steps, 1e-12, 1.0)


def _anneal(run, options):
    """Cool from t0 until the stage-end energy settles (Table 1's normalized-change stop); return the stages."""
    temperature, history = options["t0"], []
    while True:
        for _ in range(options["adjust"]):
            accepted = np.zeros(run.objective.n)
            for _ in range(options["cycles"]):
                current = run.sweep(temperature, accepted)
            run.adapt_steps(accepted)
        history.append(current)
        recent = history[-options["patience"] - 1:]
        if (len(recent) > options["patience"] and max(recent) - min(recent) <= options["ftol"]
                and current - run.best[1] / run.scale <= options["ftol"]):
            return len(history)
        temperature *= options["cooling"]
        run.weight *= options["growth"]
        if options["reset"]:
            run.x, run.fx = run.best[0].copy(), run.best[1]


def _quench(run, options):
    """Zero-temperature sweeps from the best point until every step is below xtol; return the rounds."""
    run.x, run.fx = run.best[0].copy(), run.best[1]
    rounds = 0
    while run.steps.max() > options["xtol"]:
        rounds += 1
        accepted = np.zeros(run.objective.n)
        for _ in range(options["cycles"]):
            run.sweep(0.0, accepted)
        run.adapt_steps(accepted)
    return rounds


def _solve(objective, options, seed):
    run = _Anneal(objective, options, seed)
    stages, runs = 0, 0
    try:
        while True:
            runs += 1
            stages += _anneal(run, options)
            if options["quench"]:
                stages += _quench(run, options)
            if runs > options["restarts"]:
                break
            run.x, run.fx = run.best[0].copy(), run.best[1]
            run.steps[:] = options["step"]
        message = f"normalized change below ftol after {runs} anneals"
    except BudgetExhausted:
        message = f"evaluation budget spent in anneal {runs}"
    y, value = run.best
    return SolverResult(y, value, True, message, stages)


def _check(options):
    if not (options["t0"] > 0 and 0 < options["cooling"] < 1 and 0 < options["step"] <= 1):
        raise SolverError("sa needs t0 > 0, 0 < cooling < 1 and 0 < step <= 1")
    if min(options["cycles"], options["adjust"], options["patience"]) < 1 or options["growth"] < 1:
        raise SolverError("sa needs cycles, adjust, patience >= 1 and growth >= 1")
    return {}


PLUGINS = [Plugin("sa", "roverbench", _solve, uses_gradient=False, handles_bounds=True, stochastic=True,
                  options=DEFAULTS, version="1", evals_per_n=3000, specialize=_check,
                  doc="paper: simulannealbnd -> ours, penalty-based annealing, T = t0 * 0.95^k")]
