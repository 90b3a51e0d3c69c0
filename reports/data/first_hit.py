"""First-hit costs: per run and target, the first cost at which the run's best-so-far feasible time reached it."""
import numpy as np
import pandas as pd

from roverbench.reports.data.aggregate import feasible, lower_bound_of, more_wild_target

PRECISIONS = tuple(10.0 ** -k for k in range(1, 8))   # relative targets ε of the runtime ECDF: 1e-1 ... 1e-7
RECORD = ["key", "label", "instance", "n", "nfev", "ngev", "wall_time", "best_mission_time"]


def grad_cost(store, options):
    """Value evaluations one gradient evaluation is charged: options.grad_cost, else meta.json's, else 1.0."""
    if options.grad_cost is not None:
        return float(options.grad_cost)
    return 1.0 if store.grad_cost is None else store.grad_cost


def charged(nfev, ngev, gradient, g):
    """Charged evaluations: nfev + g·ngev, g = 0 for forward-difference gradients (whose probes nfev counts)."""
    return nfev + np.where(gradient == "fd", 0.0, g) * ngev.fillna(0.0)


def records(store, g):
    """Every run's improving records (its trace rows, then its final point when feasible) with their costs:
    evals = nfev + g·ngev (g = 0 for forward-difference gradients, whose probes nfev counts already) and
    wall = wall time, plus reference_time for a run that used the harness's reference."""
    runs = store.runs
    final = feasible(runs).rename(columns={"mission_time": "best_mission_time"})[RECORD]
    rows = pd.concat([store.traces[RECORD], final] if not store.traces.empty else [final], ignore_index=True)
    cell = runs.set_index("key")
    extra = cell["reference_time"].fillna(0.0).where(cell["uses_reference"], 0.0)
    return rows.assign(evals=charged(rows["nfev"], rows["ngev"], rows["key"].map(cell["gradient"]), g),
                       wall=rows["wall_time"] + rows["key"].map(extra).astype(float))


def first_hits(recs, targets):
    """Per (key, target) row of `targets`: the least evals and wall of the records at or below its f_target
    (the first hit, since both grow along a run); inf when the run never reached it."""
    hit = recs.merge(targets, on="key")
    least = hit[hit["best_mission_time"] <= hit["f_target"]].groupby(["key", "target"])[["evals", "wall"]].min()
    joined = targets.join(least, on=["key", "target"])
    return joined.fillna({"evals": np.inf, "wall": np.inf})


def more_wild_targets(runs, tau):
    """The profiles' target of every run: the Moré–Wild threshold f_L + τ(f(x0) − f_L)."""
    return pd.DataFrame({"key": runs["key"], "target": tau, "f_target": more_wild_target(runs, tau)})


def precision_targets(runs, precisions=PRECISIONS):
    """The runtime ECDF's targets of every run: f_L + ε|f_L| for each relative precision ε."""
    f_l = lower_bound_of(runs, runs)
    return pd.concat([pd.DataFrame({"key": runs["key"], "target": eps, "f_target": f_l + eps * np.abs(f_l)})
                      for eps in precisions], ignore_index=True)


def run_hits(store, options, targets):
    """first_hits of `targets` under the report's grad cost, with each run's label and problem joined."""
    hits = first_hits(records(store, grad_cost(store, options)), targets)
    cells = store.runs[["key", "label", "instance", "instance_label", "n", "seed", "stochastic"]]
    return cells.merge(hits, on="key")
