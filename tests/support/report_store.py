"""A synthetic store every report test reads, and fake problems the path figures can rebuild."""
import json

import numpy as np
import pandas as pd

from support.stores import STARTED, write_store

PAPER = ["interior-point", "sqp", "active-set", "quasi-newton", "sa"]
MULTISTART = "multistart[local=quasi-newton,k=8]"
WALL = {"interior-point": 0.4, "sqp": 0.3, "active-set": 0.2, "quasi-newton": 0.1, "sa": 2.0, MULTISTART: 0.8}
EVALS = {"interior-point": 40, "sqp": 30, "active-set": 25, "quasi-newton": 20, "sa": 500, MULTISTART: 160}
REFERENCE_COLUMNS = ["t_ref", "gap", "best_known_n", "gap_best"]
GRAD_COST = 1.5     # meta.json's grad_cost and the declared charge of a gradient: charged = nfev + 1.5 ngev


def straight_time(ts):
    return 540.0 + 20.0 * ts


def best_known(ts, n):
    """Best N-waypoint time of terrain ts: improves by 0.5 s per extra waypoint."""
    return straight_time(ts) - 20.0 - ts - 0.5 * (n - 3)


def miss(solver, ts, seed):
    """Relative excess over best_known: terrain 1 traps the five paper schemes 2 % above it (they agree);
    SA misses by 1e-5 on terrain 0 (passes the Moré–Wild test) and by 0.4 % with seed 1 on terrain 2."""
    if ts == 1 and solver in PAPER:
        return 0.02
    if solver == "sa":
        return {0: 1e-5, 2: 0.004 if seed == 1 else 0.0}.get(ts, 0.0)
    return 0.0


def gaussian(ts):
    """The default problem of terrain ts: the gaussian map of seed ts."""
    return "gaussian", {"seed": ts}


def cell_rows(solvers, ns, terrain_seeds, failed, problem_of):
    rows = []
    for ts in terrain_seeds:
        problem, params = problem_of(ts)
        zoned = bool(params.get("zones"))
        for n in ns:
            for solver in solvers:
                for seed in ([0, 1] if solver == "sa" else [0]):
                    status = failed.get((solver, ts, n, seed), "converged")
                    t = best_known(ts, n) * (1 + miss(solver, ts, seed))
                    if status in ("budget", "infeasible"):
                        t *= 1.01
                    t = np.nan if status in ("error", "timeout") else t
                    y = None if np.isnan(t) else list(1250 + 300 * np.sin(np.pi * np.arange(1, n + 1) / (n + 1)))
                    key = f"{solver}|{ts}|{n}|{seed}"
                    st = straight_time(ts)
                    rows.append(dict(
                        key=key, config_hash="h", problem=problem, problem_params=json.dumps(params),
                        terrain_seed=params.get("seed"), n=n, m=1000, solver=solver,
                        solver_family="global" if solver == MULTISTART else "paper",
                        solver_params="{}", stochastic=solver == "sa", seed=seed, gradient="exact",
                        budget=500 * n, status=status, message="" if status == "converged" else status,
                        plugin_success=status == "converged", uses_reference=False, reference_time=0.0,
                        mission_time=t, straight_time=st, improvement=st - t, improvement_pct=(st - t) / st * 100,
                        wall_time=WALL[solver] * n / 6 + 0.1 * seed, cpu_time=WALL[solver] * n / 6,
                        nfev=EVALS[solver] * n, ngev=EVALS[solver] * n // 2, nit=10, min_speed=9.0,
                        charged=EVALS[solver] * n + GRAD_COST * (EVALS[solver] * n // 2), charge_gradient=GRAD_COST,
                        straight_feasible=True, first_feasible=np.nan if np.isnan(t) else st,
                        best_known_by="reference",
                        stalled=False, bound_violation=0.5 if status == "infeasible" and not zoned else 0.0,
                        max_violation=3.0 if status == "infeasible" and zoned else 0.0,
                        feasible=status != "infeasible", y=y,
                        t_ref=st - 30.0 - ts,
                        gap=(t - (st - 30.0 - ts)) / (st - 30.0 - ts), best_known_n=best_known(ts, n),
                        gap_best=(t - best_known(ts, n)) / best_known(ts, n), calibration=0.01,
                        started_at=STARTED))
    return pd.DataFrame(rows)


def trace_rows(runs):
    """Four improving records per cell from the straight line down to its final time (the harness's columns)."""
    rows = []
    for r in runs[runs["mission_time"].notna()].itertuples():
        for frac in (0.0, 0.25, 0.5, 1.0):
            rows.append(dict(key=r.key, solver=r.solver, problem_key=f"gaussian|{r.terrain_seed}", n=r.n, seed=r.seed,
                             nfev=max(1, int(frac * r.nfev)), ngev=int(frac * r.ngev),
                             charged=max(1, int(frac * r.nfev)) + GRAD_COST * int(frac * r.ngev),
                             wall_time=frac * r.wall_time,
                             best_mission_time=r.straight_time + frac * (r.mission_time - r.straight_time)))
    return pd.DataFrame(rows)


def iterate_rows(runs):
    """Five iterates of every quasi-Newton cell at N = 10, from the straight line to the final y."""
    rows = []
    for r in runs[(runs["solver"] == "quasi-newton") & (runs["n"] == 10) & runs["mission_time"].notna()].itertuples():
        for i in range(5):
            y = 1250 + (np.asarray(r.y) - 1250) * i / 4
            rows.append(dict(key=r.key, solver=r.solver, iteration=i, y=list(y),
                             mission_time=r.straight_time + i / 4 * (r.mission_time - r.straight_time)))
    return pd.DataFrame(rows)


def make_store(path, solvers=(*PAPER, MULTISTART), ns=(3, 6, 10), terrain_seeds=(0, 1, 2), failed=None,
               traces=True, iterates=True, reference=True, meta=True, parts=1, problem_of=gaussian):
    """Write a synthetic store under `path` with the harness's layout; returns path. Terrain ts is the problem
    problem_of(ts) = (source, params) and has the times of straight_time(ts), best_known(ts, n) and miss()."""
    runs = cell_rows(list(solvers), list(ns), list(terrain_seeds), failed or {}, problem_of)
    if not reference:
        runs[REFERENCE_COLUMNS] = np.nan
        runs["best_known_by"] = None
    meta = {"config_name": "synthetic", "config_hash": "abc123", "config_text": "[grid]\nn = [3, 6, 10]\n",
            "started_at": "2026-12-13T10:00:00", "finished_at": "2026-12-13T10:01:00", "git_commit": "deadbeef",
            "packages": {"numpy": np.__version__}, "cpu": "test cpu", "workers": 2, "executor": "local",
            "grad_cost": GRAD_COST, "wall_time": 62.107485843999996} if meta else None
    return write_store(path, runs, trace_rows(runs) if traces else (), iterate_rows(runs) if iterates else (),
                       parts, meta)


class FakeTerrain:
    """A 5 km × 2.5 km grid with two hills, standing in for problems.Terrain."""
    x = np.linspace(0.0, 5000.0, 41)
    y = np.linspace(0.0, 2500.0, 21)
    z = 150 + 5 * np.exp(-(((x[:, None] - 1700) / 600) ** 2 + ((y[None, :] - 1250) / 500) ** 2))


class FakeProblem:
    """The part of problems.Problem the report uses: terrain, start, goal, x_nodes, straight_line(), evaluate(),
    max_speed_deviation()."""
    def __init__(self, n, vehicle=None):
        self.n, self.terrain, self.vehicle = n, FakeTerrain(), vehicle or {}
        self.start, self.goal = (0.0, 1250.0), (5000.0, 1250.0)
        self.x_nodes = np.arange(1, n + 1) * 5000.0 / (n + 1)

    def straight_line(self):
        return np.full(self.n, 1250.0)

    def evaluate(self, y):
        """Any path takes 600 s under the exact model (infeasible under slope-limited), 500 s under seed."""
        model = self.vehicle.get("model", "seed")
        return {"mission_time": {"exact": 600.0, "slope-limited": 650.0}.get(model, 500.0),
                "feasible": model != "slope-limited"}

    def max_speed_deviation(self, y):
        """0.1 under seed, 0.3 under exact, 0.2 under slope-limited."""
        return {"exact": 0.3, "slope-limited": 0.2}.get(self.vehicle.get("model", "seed"), 0.1)


def install_fake_problems(monkeypatch, calls=None):
    """Make problems.make return a FakeProblem (recording its arguments in `calls`)."""
    from roverbench import problems

    def make(source, n, **params):
        if calls is not None:
            calls.append((source, n, params))
        return FakeProblem(n, params.get("vehicle"))
    monkeypatch.setattr(problems, "make", make, raising=False)


# A zoned terrain whose straight line crosses the zones (548.22 s, faster than any feasible path) and a plain one.
# Per terrain seed: straight time, straight feasible, best_known_n, best_known_by, and per run (solver, seed) its
# first feasible value and final time.
CROSSED = {5: (548.22, False, 574.46, "sa seed 0",
               {("sa", 0): (612.0, 574.46), ("sa", 1): (630.0, 574.55), ("sqp", 0): (601.5, 580.0),
                ("COBYLA", 0): (640.0, 574.52)}),
           6: (560.0, True, 540.0, "reference",
               {("sa", 0): (560.0, 540.01), ("sa", 1): (560.0, 540.5), ("sqp", 0): (560.0, 540.0),
                ("COBYLA", 0): (560.0, 541.0)})}
CROSSED_ZONES = [{"circle": [1250.0 * k, 1250.0, 400.0]} for k in (1, 2, 3)]


def crossed_store(path, changes=None):
    """CROSSED as a store at N = 4 (no traces): terrain 5 with three 400 m zones on its straight line, terrain 6
    without zones; `changes` maps (terrain seed, solver, seed) -> {column: value}."""
    rows = []
    for ts, (straight, crossed_ok, best, by, cells) in CROSSED.items():
        params = {"seed": ts, "zones": CROSSED_ZONES} if not crossed_ok else {"seed": ts}
        for (solver, seed), (first, t) in cells.items():
            rows.append({**dict(
                key=f"{solver}|{ts}|{seed}", problem="gaussian", problem_params=json.dumps(params), terrain_seed=ts,
                n=4, m=1000, solver=solver, solver_family="scipy", stochastic=solver == "sa", seed=seed,
                gradient="exact", budget=12000, status="converged", mission_time=t, straight_time=straight,
                straight_feasible=crossed_ok, first_feasible=first, best_known_n=best, best_known_by=by,
                nfev=100, ngev=50, charged=175.0, wall_time=0.2, cpu_time=0.2, bound_violation=0.0,
                max_violation=0.0, feasible=True, plugin_success=True, started_at=STARTED),
                **(changes or {}).get((ts, solver, seed), {})})
    return write_store(path, rows, meta={"config_name": "crossed", "grad_cost": GRAD_COST})
