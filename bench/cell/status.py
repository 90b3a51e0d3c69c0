"""The one status rule: what the harness observed decides a cell's status, never the plugin's own flag.

converged   the plugin stopped by its own test before the budget ran out
budget      the budget ran out: the harness refused an evaluation, or the plugin stopped at the budget
            (fewer than slack(n, budget) = max(n + 1, 1 % of the budget) charged evaluations left: not even
            one forward-difference gradient, or a population step that no longer fits)
limit       the library's own cap (an iteration limit the options set) ended the run before its
            convergence test and before the budget: the plugin names the cap (SolverResult.limit), and
            claiming it can only cost the plugin a converged verdict
infeasible  the final point is not feasible as the problem judges it (evaluation["feasible"]: off the
            bounds, or inside a keep-out zone by more than results.contract.ZONE_TOL = 1e-3 m)
error       the plugin raised, returned a malformed or non-finite result, or no point exists, or a compiled
            plugin changed the harness's fields of its counted handle (objective.tampered)
timeout     the cell exceeded its wall-clock limit (set by the executor)
"""
import math


def slack(n, max_evals):
    """Evaluations left below which a plugin that stops has stopped at the budget, not by its own test."""
    return max(n + 1, math.ceil(0.01 * max_evals))


def judge(objective, evaluation, *, errored=False, limit=""):
    """The status of a solve from the counted objective's observations and the final point's evaluation
    (`limit`: the cap the plugin says ended it, if any)."""
    if errored or objective.tampered or not evaluation or not math.isfinite(evaluation.get("mission_time", math.nan)):
        return "error"
    if not evaluation.get("feasible", True):
        return "infeasible"
    left = objective.max_evals - objective.charged
    if objective.exhausted or left < slack(objective.n, objective.max_evals):
        return "budget"
    return "limit" if limit else "converged"
