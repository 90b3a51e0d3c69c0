"""Solver labels: the solver's name, with its gradient mode and its budget wherever the store has several of
them, so that runs of different budgets are never pooled; and a budget as a reader reads it."""
import numpy as np
import pandas as pd


def budget_class(budget, n):
    """A cell's budget as a rule: '3000·N' when it is a multiple of N, else the total ('1,201'); 'unknown'."""
    if not np.isfinite(budget):
        return "unknown"
    return f"{int(budget) // n}·N" if int(budget) % n == 0 else f"{int(budget):,}"


def budget_at(budget, n):
    """A cell's budget in charged evaluations, with its multiple of N when it is one: '18,000 (3000·N)'."""
    if not np.isfinite(budget):
        return "unknown"
    return f"{int(budget):,}" + (f" ({int(budget) // n}·N)" if int(budget) % n == 0 else "")


def solver_labels(runs):
    """A label per row: the solver, then in brackets its gradient mode when the store holds several and it is not
    exact ('quasi-newton [fd]'), its budget (budget_class) on every row of a solver that ran several budgets on one
    problem ('sa [budget 50·N]'), and, when the rows come from several stores, its store wherever the same label
    comes from more than one ('sa [mine]', 'sa [budget 50·N, suite]'): no two stores' runs pool under one name."""
    several_modes = runs["gradient"].nunique() > 1
    budgets = runs.groupby(["solver", "gradient", "instance", "n"], observed=True)["budget"].transform("nunique")
    several = budgets.groupby(runs["solver"]).transform("max").fillna(1) > 1
    parts = []
    for gradient, budget, n, many in zip(runs["gradient"], runs["budget"], runs["n"], several):
        part = [gradient] if several_modes and gradient != "exact" else []
        if many and np.isfinite(budget):
            part.append(f"budget {budget_class(budget, n)}")
        parts.append(part)
    base = pd.Series([f"{s} [{', '.join(p)}]" if p else s for s, p in zip(runs["solver"], parts)], index=runs.index)
    if "store" in runs and runs["store"].nunique() > 1:
        clash = base.groupby(runs["store"].to_numpy()).unique().explode().value_counts()
        clash = set(clash[clash > 1].index)
        for i, (label, store) in enumerate(zip(base, runs["store"])):
            if label in clash:
                parts[i] = [*parts[i], str(store)]
        base = pd.Series([f"{s} [{', '.join(p)}]" if p else s for s, p in zip(runs["solver"], parts)],
                         index=runs.index)
    return base
