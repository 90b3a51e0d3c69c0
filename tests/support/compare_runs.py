"""Synthetic runs tables for compare: deterministic and stochastic solvers over seeds."""
import hashlib
import json

import numpy as np
import pandas as pd

from support.stores import STARTED, write_store

DETERMINISTIC = ["scipy:SLSQP", "nlopt:LN_COBYLA"]
STOCHASTIC = "sa"
SEEDS = range(5)
CALIBRATION = 0.05  # s: the calibration kernel time recorded by the run
TIMES = ["wall_time", "cpu_time"]  # a single-threaded solve that gets slower takes longer on both clocks


def make_runs(rng_seed=0, seeds=SEEDS):
    """A runs table following the store schema: 2 deterministic solvers x 6 instances, SA x 6 x 5 seeds."""
    rng = np.random.default_rng(rng_seed)
    rows = []
    for terrain_seed in range(3):
        for n in (4, 8):
            straight = 100.0 + 10 * terrain_seed + n
            cells = [(solver, False, 0) for solver in DETERMINISTIC]
            cells += [(STOCHASTIC, True, seed) for seed in seeds]
            for solver, stochastic, seed in cells:
                identity = f"{solver}|gaussian|{terrain_seed}|{n}|{seed}"
                mission = straight * (0.9 + 0.02 * rng.random())
                wall = float(rng.lognormal(np.log(0.02), 0.5))
                nfev = int(rng.integers(20, 200))
                rows.append({
                    "key": hashlib.sha1(identity.encode()).hexdigest()[:16], "config_hash": "c0ffee",
                    "problem": "gaussian", "problem_params": json.dumps({"seed": terrain_seed}),
                    "problem_key": f"gaussian|{terrain_seed}|{n}",
                    "terrain_seed": terrain_seed, "n": n, "m": 1000, "solver": solver,
                    "solver_family": solver.split(":")[0], "solver_params": "{}", "stochastic": stochastic,
                    "seed": seed, "gradient": "exact", "budget": 500 * n, "status": "converged", "message": "",
                    "mission_time": mission, "straight_time": straight, "improvement": straight - mission,
                    "improvement_pct": 100 * (straight - mission) / straight,
                    "wall_time": wall, "cpu_time": 0.98 * wall,
                    "nfev": nfev, "ngev": nfev if solver == "scipy:SLSQP" else 0, "nit": nfev // 3,
                    "min_speed": 8.0, "stalled": False, "bound_violation": 0.0, "y": list(rng.random(n)),
                    "t_ref": np.nan, "gap": np.nan, "best_known_n": np.nan, "gap_best": np.nan,
                    "calibration": CALIBRATION, "started_at": STARTED})
    return pd.DataFrame(rows)


def write_runs(directory, runs):
    """A store at `directory` holding the runs table `runs`."""
    return write_store(directory, runs, meta={"config": {"name": "synthetic"}})
