"""`sa`'s compiled path: annealing.py's algorithm (Corana steps, block moves, bound penalty, stages, quench,
reheats, re-quenches) as one numba call on the harness's compiled counted objective, for problems it covers.

Without constraints the penalty is the bound term alone. Randomness is numba's generator seeded with a 32-bit
word derived from the solver seed (the same seed, the same run). The run state lives in arrays: `real` holds
FX, EXCESS, BEST_F, BEST_EXCESS, WEIGHT, SCALE and `ints` EVALS (spent by this run), STAGES.
"""
import collections

import numba
import numpy as np

from roverbench.solvers.compiled import counted_value

FX, EXCESS, BEST_F, BEST_EXCESS, WEIGHT, SCALE = range(6)
EVALS, STAGES = range(2)
ANNEAL, QUENCH, REQUENCH = range(3)       # the phase the budget cut
PHASES = ("anneal", "quench", "requench")

Run = collections.namedtuple("Run", ["x", "candidate", "best", "steps", "accepted", "lo", "hi", "width", "real",
                                     "ints"])
Settings = collections.namedtuple("Settings", ["t0", "cooling", "step", "cycles", "adjust", "ftol", "patience",
                                               "penalty", "growth", "xtol", "block", "stop_at", "quench",
                                               "max_weight"])


@numba.njit(cache=True)
def _violation(y, lo, hi, width):
    """Bound violations per width (0 inside the box)."""
    total = 0.0
    for i in range(y.size):
        if y[i] < lo[i]:
            total += (lo[i] - y[i]) / width[i]
        elif y[i] > hi[i]:
            total += (y[i] - hi[i]) / width[i]
    return total


@numba.njit(cache=True)
def _sweep(h, run, temperature, block):
    """One Metropolis pass over the coordinates: (energy after it, False if the budget refused a move)."""
    real, n = run.real, run.x.size
    current = real[FX] / real[SCALE] + real[WEIGHT] * real[EXCESS]
    for i in range(n):
        last = np.random.randint(i, n) + 1 if np.random.random() < block else i + 1
        shift = np.random.uniform(-1.0, 1.0) * run.steps[i]
        run.candidate[:] = run.x
        for j in range(i, last):
            run.candidate[j] += shift * run.width[j]
        value = counted_value(h, run.candidate)
        if value != value:
            return current, False
        run.ints[EVALS] += 1
        excess = _violation(run.candidate, run.lo, run.hi, run.width)
        trial = value / real[SCALE] + real[WEIGHT] * excess
        if trial <= current or (temperature > 0 and np.random.random() < np.exp((current - trial) / temperature)):
            run.x[:] = run.candidate
            real[FX], real[EXCESS], current = value, excess, trial
            run.accepted[i] += 1
            if excess < real[BEST_EXCESS] or (excess == real[BEST_EXCESS] and value < real[BEST_F]):
                run.best[:] = run.candidate
                real[BEST_F], real[BEST_EXCESS] = value, excess
    return current, True


@numba.njit(cache=True)
def _stage(h, run, s, temperature):
    """`adjust` rounds of `cycles` sweeps, each followed by Corana's step adaptation: (energy, budget left)."""
    current = 0.0
    for _ in range(s.adjust):
        run.accepted[:] = 0.0
        for _ in range(s.cycles):
            current, ok = _sweep(h, run, temperature, s.block)
            if not ok:
                return current, False
        for i in range(run.steps.size):
            ratio = run.accepted[i] / s.cycles
            if ratio > 0.6:
                run.steps[i] *= 1.0 + 2.0 * (ratio - 0.6) / 0.4
            elif ratio < 0.4:
                run.steps[i] /= 1.0 + 2.0 * (0.4 - ratio) / 0.4
            run.steps[i] = min(max(run.steps[i], 1e-12), 1.0)
    run.ints[STAGES] += 1
    return current, True


@numba.njit(cache=True)
def _anneal(h, run, s):
    """Cool from t0 until the stage-end energy settles: (settled, budget left)."""
    temperature, history, count = s.t0, np.empty(s.patience + 1), 0
    stage_cost = s.adjust * s.cycles * run.x.size
    while run.ints[EVALS] + stage_cost <= s.stop_at:
        energy, ok = _stage(h, run, s, temperature)
        if not ok:
            return False, False
        history[count % history.size] = energy
        count += 1
        if count > s.patience and history.max() - history.min() <= s.ftol:
            return True, True
        temperature *= s.cooling
        run.real[WEIGHT] = min(run.real[WEIGHT] * s.growth, s.max_weight)
    return False, True


@numba.njit(cache=True)
def _from_best(run):
    run.x[:] = run.best
    run.real[FX], run.real[EXCESS] = run.real[BEST_F], run.real[BEST_EXCESS]


@numba.njit(cache=True)
def _quench(h, run, s):
    """Zero-temperature stages from the best point until every step is below xtol: budget left."""
    _from_best(run)
    while run.steps.max() > s.xtol:
        if not _stage(h, run, s, 0.0)[1]:
            return False
    return True


@numba.njit(cache=True)
def _restart(run, s):
    _from_best(run)
    run.steps[:] = s.step


@numba.njit(cache=True)
def _start(h, run, s):
    """Evaluate the start point (free when it is the harness's) and make it the current and best point."""
    fx = counted_value(h, run.x)
    excess = _violation(run.x, run.lo, run.hi, run.width)
    run.real[FX] = run.real[BEST_F] = fx
    run.real[EXCESS] = run.real[BEST_EXCESS] = excess
    run.real[WEIGHT], run.real[SCALE] = s.penalty, abs(fx) if fx != 0.0 else 1.0
    run.best[:] = run.x
    return fx == fx


@numba.njit(cache=True)
def anneal(h, run, s, seed):
    """The whole run until the budget ends it: (anneals, settled, last settled, stages of the last anneal, the
    phase the budget cut, re-quenches); anneals 0 if the budget refused even the start point."""
    np.random.seed(seed)
    anneals = settled = requenches = stages = first = 0
    last_settled, ok, cut = False, _start(h, run, s), ANNEAL
    while ok:
        anneals, first, cut = anneals + 1, run.ints[STAGES], ANNEAL
        last_settled, ok = _anneal(h, run, s)
        if not ok:
            break
        settled, stages = settled + last_settled, run.ints[STAGES] - first
        if s.quench:
            cut = QUENCH
            ok = _quench(h, run, s)
            if not ok or run.ints[EVALS] >= s.stop_at:
                break
        _restart(run, s)
    while ok:
        cut = REQUENCH
        requenches += 1
        _restart(run, s)
        ok = _quench(h, run, s)
    if cut == ANNEAL:
        stages = run.ints[STAGES] - first + 1
    return anneals, settled, last_settled, stages, cut, requenches


def solve(handle, objective, options, seed, max_weight, stop_at):
    """Anneal on the live `handle` from objective.x0, quenching from `stop_at` evaluations on: (best y, its value,
    anneal's counts, stages in all)."""
    lo, hi = objective.bounds
    n = objective.n
    run = Run(objective.x0.copy(), np.empty(n), np.empty(n), np.full(n, float(options["step"])), np.zeros(n), lo, hi,
              hi - lo, np.empty(6), np.array([1, 0], dtype=np.int64))
    settings = Settings(float(options["t0"]), float(options["cooling"]), float(options["step"]), int(options["cycles"]),
                        int(options["adjust"]), float(options["ftol"]), int(options["patience"]),
                        float(options["penalty"]), float(options["growth"]), float(options["xtol"]),
                        float(options["block"]), float(stop_at), bool(options["quench"]), float(max_weight))
    word = int(np.random.SeedSequence(seed).generate_state(1)[0])
    counts = anneal(handle, run, settings, word)
    return run.best.copy(), float(run.real[BEST_F]), counts, int(run.ints[STAGES])
