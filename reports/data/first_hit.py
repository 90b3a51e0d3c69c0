"""First-hit costs: per run and target, the first cost at which the run's best-so-far feasible time reached it."""
import numpy as np
import pandas as pd

from roverbench.bench.results import anchors
from roverbench.reports.data.aggregate import lower_bound_of, more_wild_target, usable
from roverbench.reports.data.keys import keys_at, rows_of, taken

PRECISIONS = tuple(10.0 ** -k for k in range(1, 8))   # ECDF targets: the share ε of the achievable improvement left


def grad_cost(store, options):
    """Value evaluations one gradient is charged in rows without a charged count (older stores): options.grad_cost,
    else meta.json's, else 1.0."""
    if options.grad_cost is not None:
        return float(options.grad_cost)
    return 1.0 if store.grad_cost is None else store.grad_cost


def charged(nfev, ngev, gradient, g, stored=None):
    """Charged evaluations: the harness's `stored` count where there is one, else nfev + g·ngev, g = 0 for
    forward-difference gradients (whose probes nfev counts)."""
    legacy = nfev + np.where(gradient == "fd", 0.0, g) * ngev.fillna(0.0)
    return legacy if stored is None else stored.where(np.isfinite(stored), legacy)


def records(store, g):
    """Every run's improving records (its trace rows, then its final point when it counts: usable) with their
    key, label and N and their costs: evals = the charged evaluations (older stores: nfev + g·ngev) and
    wall = wall time, plus reference_time for a run that used the harness's reference."""
    runs = store.runs
    traced = rows_of(store.traces["key"], runs) if not store.traces.empty else np.zeros(0, np.int32)
    mine = traced >= 0
    cell = np.concatenate([traced[mine], np.flatnonzero(usable(runs)).astype(np.int32)])
    final = runs.iloc[cell[mine.sum():]]

    def both(trace_column, run_column):
        ours = store.traces[trace_column].to_numpy(float)[mine] if len(traced) else np.zeros(0)
        return np.concatenate([ours, final[run_column].to_numpy(float)])
    nfev, ngev, stored = both("nfev", "nfev"), pd.Series(both("ngev", "ngev")), pd.Series(both("charged", "charged"))
    extra = runs["reference_time"].fillna(0.0).where(runs["uses_reference"], 0.0).to_numpy(float)[cell]
    return pd.DataFrame({"key": keys_at(cell, runs), "label": taken(runs["label"], cell),
                         "n": runs["n"].to_numpy()[cell],
                         "best_mission_time": both("best_mission_time", "mission_time"),
                         "evals": charged(nfev, ngev, runs["gradient"].to_numpy()[cell], g, stored).to_numpy(float),
                         "wall": both("wall_time", "wall_time") + extra})


def run_order(run, cost):
    """Positions ordering records by run, then by cost (stable). Records come grouped by run, each run's in rising
    cost, so a stable sort by run (a merge of sorted stretches) does nearly all of it; only runs still out of
    order are sorted by cost again."""
    order = np.argsort(run, kind="stable")
    run, cost = run[order], cost[order]
    down = np.flatnonzero((run[1:] == run[:-1]) & ~(cost[1:] >= cost[:-1]))    # NaN counts as out of order
    if len(down):
        redo = np.flatnonzero(np.isin(run, run[down + 1]))
        order[redo] = order[redo][np.lexsort((cost[redo], run[redo]))]
    return order


def first_hits(recs, targets):
    """Per (key, target) row of `targets`: the least evals and the least wall of the records at or below its
    f_target; inf when the run never reached it. Per measure, a run's records in its order with the best time
    so far: the first hit of f_target is the record whose best so far is the largest one still at or below it
    (an as-of join by the run's number, so memory stays records + targets, not their product)."""
    joined = targets.reset_index(drop=True)
    cells = pd.Index(pd.unique(joined["key"]))         # the runs targeted, numbered
    order = pd.DataFrame({"row": np.arange(len(joined)), "cell": cells.get_indexer(joined["key"]).astype(np.int32),
                          "f_target": joined["f_target"].to_numpy(float)})
    order = order.dropna(subset=["f_target"]).sort_values("f_target", kind="stable")
    cell = cells.get_indexer(pd.Series(recs["key"]).astype("category")).astype(np.int32)
    mine = cell >= 0
    cell, best = cell[mine], recs["best_mission_time"].to_numpy(float)[mine]
    for measure in ("evals", "wall"):
        cost = recs[measure].to_numpy(float)[mine]
        ranked = run_order(cell, cost)
        run, cost = cell[ranked], cost[ranked]
        so_far = pd.Series(best[ranked]).groupby(run, sort=False).cummin().to_numpy()[::-1]
        run, cost = run[::-1], cost[::-1]               # a stable sort by best so far of the records taken in
        by_value = np.argsort(so_far, kind="stable")    # falling cost puts a run's costlier record first among equals
        progress = pd.DataFrame({"cell": run[by_value], "so_far": so_far[by_value], measure: cost[by_value]})
        hit = pd.merge_asof(order, progress, left_on="f_target", right_on="so_far", by="cell", direction="backward")
        joined[measure] = pd.Series(hit[measure].to_numpy(float), index=hit["row"].to_numpy()).reindex(
            joined.index).fillna(np.inf)
    return joined


def more_wild_targets(runs, tau):
    """The profiles' target of every run: the Moré–Wild threshold f_L + τ(f(x0) − f_L)."""
    return pd.DataFrame({"key": runs["key"], "target": tau, "f_target": more_wild_target(runs, tau)})


def precision_targets(runs, precisions=PRECISIONS):
    """The runtime ECDF's targets of every run: f_L + ε (f(x0) − f_L) for each ε, the share of the achievable
    improvement still missing (f(x0) the start value: a run at its start has reached none)."""
    f_l = lower_bound_of(runs, runs)
    return pd.concat([pd.DataFrame({"key": runs["key"], "target": eps,
                                    "f_target": anchors.targets(runs["f0"], f_l, eps)})
                      for eps in precisions], ignore_index=True)


def run_hits(store, options, targets):
    """first_hits of `targets` under the report's grad cost, with each run's label and problem joined. A run that
    failed (infeasible, error, timeout) reached no target: whatever its trace passed, its answer is a miss."""
    runs = store.runs
    recs = records(store, grad_cost(store, options))
    failed = pd.Index(runs.loc[~usable(runs), "key"])
    hits = first_hits(recs[failed.get_indexer(recs["key"]) < 0], targets)
    cell = rows_of(hits["key"], runs)
    hits = hits[cell >= 0].reset_index(drop=True)
    columns = {c: taken(runs[c], cell[cell >= 0]) for c in ("label", "instance", "instance_label", "n", "seed",
                                                             "stochastic")}
    return pd.concat([hits, pd.DataFrame(columns)], axis=1)
