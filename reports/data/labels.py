"""Solver labels: the solver's name, with its gradient mode and its budget wherever the store has several of
them, so that runs of different budgets are never pooled; and a budget as a reader reads it."""
import numpy as np
import pandas as pd


def budget_rule(budgets, ns):
    """One budget rule of rows as text: '3000·N' when every budget is that multiple of its N, else the total
    ('1,200') when they share one, else their range."""
    budgets, ns = np.asarray(budgets, float), np.asarray(ns, float)
    if not len(budgets) or not np.isfinite(budgets).all():
        return "unknown"
    per = budgets / ns
    if np.all(per == np.round(per)) and len(set(per)) == 1:
        return f"{int(per[0])}·N"
    if len(set(budgets)) == 1:
        return f"{int(budgets[0]):,}"
    return f"{int(budgets.min()):,}–{int(budgets.max()):,}"


def budget_at(budget, n):
    """A cell's budget in charged evaluations, with its multiple of N when it is one: '18,000 (3000·N)'."""
    if not np.isfinite(budget):
        return "unknown"
    return f"{int(budget):,}" + (f" ({int(budget) // n}·N)" if int(budget) % n == 0 else "")


def solver_labels(runs):
    """A label per row: the solver, then in brackets its gradient mode when the store holds several and it is not
    exact ('quasi-newton [fd]'), and its budget when the solver ran several budgets on one problem
    ('sa [budget 50·N]')."""
    several_modes = runs["gradient"].nunique() > 1
    cell = ["solver", "gradient", "instance", "n"]
    rank = runs.groupby(cell, observed=True)["budget"].rank(method="dense")
    several = rank.groupby(runs["solver"]).transform("max").fillna(1) > 1
    rules = {key: budget_rule(rows["budget"], rows["n"])
             for key, rows in runs.groupby([runs["solver"], runs["gradient"], rank], observed=True)}
    labels = []
    for solver, gradient, r, many in zip(runs["solver"], runs["gradient"], rank, several):
        parts = [gradient] if several_modes and gradient != "exact" else []
        if many and np.isfinite(r):
            parts.append(f"budget {rules[(solver, gradient, r)]}")
        labels.append(f"{solver} [{', '.join(parts)}]" if parts else solver)
    return pd.Series(labels, index=runs.index)
