"""A hand-made store whose every first hit is known by hand (report tests of first hits and profiles)."""
import json

import pandas as pd

from support.stores import write_store

# key: solver, N, seed, stochastic, status, final mission time, nfev, ngev, wall time, uses_reference, reference_time
RUNS = {"da0": ("dual_annealing", 4, 0, True, "budget", 500.0, 12000, 500, 12.0, False, 0.0),
        "da1": ("dual_annealing", 4, 1, True, "budget", 500.0, 12000, 300, 12.0, False, 0.0),
        "qn": ("quasi-newton", 4, 0, False, "converged", 500.02, 50, 45, 0.05, False, 0.0),
        "rp": ("reference-polish", 4, 0, False, "converged", 500.0, 12, 6, 0.02, True, 3.0),
        "qn9": ("quasi-newton", 9, 0, False, "converged", 490.0, 70, 55, 0.07, False, 0.0)}


# improving records (nfev, ngev, wall time, best-so-far feasible mission time); da1's final 500 s is not in its trace
TRACES = {"da0": [(1, 0, 0.0, 600.0), (100, 10, 0.1, 520.0), (300, 20, 0.3, 500.04), (9000, 400, 9.0, 500.0)],
          "da1": [(1, 0, 0.0, 600.0), (200, 5, 0.2, 540.0), (4000, 100, 4.0, 501.0)],
          "qn": [(1, 0, 0.0, 600.0), (20, 20, 0.02, 510.0), (40, 40, 0.04, 500.02)],
          "rp": [(1, 0, 0.0, 600.0), (10, 5, 0.01, 500.0)],
          "qn9": [(1, 0, 0.0, 600.0), (60, 50, 0.06, 490.0)]}
BEST_KNOWN = {4: 500.0, 9: 490.0}     # f_L; the straight line f(x0) takes 600 s at both N


def first_hit_store(path, grad_cost=1.5, legacy_traces=False, **changes):
    """Write RUNS and TRACES as a store (meta grad_cost unless None); `changes` maps key -> {column: value}."""
    rows = []
    for key, (solver, n, seed, stochastic, status, t, nfev, ngev, wall, uses_ref, ref_time) in RUNS.items():
        rows.append({**dict(key=key, problem="gaussian", problem_params=json.dumps({"seed": 0}), terrain_seed=0,
                            m=1000, solver=solver, n=n, seed=seed, stochastic=stochastic, gradient="exact",
                            status=status, mission_time=t, straight_time=600.0, best_known_n=BEST_KNOWN[n],
                            nfev=nfev, ngev=ngev, wall_time=wall, bound_violation=0.0, uses_reference=uses_ref,
                            reference_time=ref_time, plugin_success=True), **changes.get(key, {})})
    traces = pd.DataFrame([dict(key=key, solver=RUNS[key][0], problem_key="gaussian|0", n=RUNS[key][1],
                                seed=RUNS[key][2], nfev=nfev, ngev=ngev, wall_time=wall, best_mission_time=best)
                           for key, recs in TRACES.items() for nfev, ngev, wall, best in recs])
    if legacy_traces:       # an older store: traces written before they had ngev, n, seed and problem_key
        write_store(path, rows, meta={} if grad_cost is None else {"grad_cost": grad_cost})
        traces[["key", "solver", "nfev", "wall_time", "best_mission_time"]].to_parquet(
            path / "traces" / "part-0.parquet", index=False)          # beside its runs part, as a store names it
        return path
    write_store(path, rows, traces, meta={} if grad_cost is None else {"grad_cost": grad_cost})
    return path
