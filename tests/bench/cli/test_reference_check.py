"""A reference beaten by a feasible point is wrong: annotate flags every row sharing it, `reference --check` exits 1."""
import json

import numpy as np
import pandas as pd

from roverbench.bench.cli.main import main
from roverbench.bench.results.annotate import annotate, violations
from roverbench.bench.results.store import Store


def _row(key, problem_key, mission_time, solver="sqp", feasible=True, n=6):
    return {"key": key, "problem_key": problem_key, "problem": "craters", "n": n, "seed": 0, "status": "converged",
            "solver": solver, "mission_time": mission_time, "bound_violation": 0.0, "feasible": feasible, "y": [1.0]}


def _store(tmp_path):
    """Terrain A (problems a6, a12: one reference, t_ref 500) and terrain B (problem b6, t_ref 600)."""
    store = Store(tmp_path).open()
    store.write([_row("1", "a6", 505.0), _row("2", "a12", 501.0, solver="sa", n=12), _row("3", "b6", 610.0)])
    store.write([_row("4", "a12", 499.0, solver="dual_annealing", feasible=False, n=12)])   # infeasible: no proof
    annotate(store, {"a6": 500.0, "a12": 500.0, "b6": 600.0})
    return store


def test_no_feasible_point_below_t_ref_flags_nothing(tmp_path):
    _store(tmp_path)
    runs = pd.read_parquet(tmp_path / "runs")
    assert not runs.reference_violated.any() and violations(runs).empty
    assert main(["reference", "--check", str(tmp_path)]) == 0


def test_a_feasible_point_below_t_ref_flags_every_row_of_that_reference(tmp_path, capsys):
    store = _store(tmp_path)
    store.write([_row("5", "a12", 498.0, solver="dual_annealing", n=12)], traces=[
        {"key": "5", "solver": "dual_annealing", "nfev": 9, "wall_time": 1.0, "best_mission_time": 497.5}])
    annotate(store, {})
    runs = pd.read_parquet(tmp_path / "runs").set_index("key")
    assert runs.reference_violated.to_dict() == {"1": True, "2": True, "3": False, "4": True, "5": True}
    assert runs.best_known_n["2"] == 497.5 and runs.best_known_n["1"] == 505.0     # the trace's better value
    found = violations(runs.reset_index())
    assert found.problem_key.tolist() == ["a12"] and found.solver[0] == "dual_annealing"
    assert np.isclose(found.below[0], 2.0 / 500.0)
    capsys.readouterr()
    assert main(["reference", "--check", str(tmp_path)]) == 1
    out = capsys.readouterr().out
    assert ("a12 (craters, N = 12): t_ref_lower 500 s (t_ref 500 s), but dual_annealing seed 0 found 498 s "
            "(0.4 % below t_ref_lower)") in out
    assert "a6: shares a violated reference" in out
    assert main(["reference", "--check", str(tmp_path), "--json"]) == 1
    report = json.loads(capsys.readouterr().out)
    assert report["flagged_problems"] == ["a6"] and report["violations"][0]["mission_time"] == 498.0


def test_check_of_a_missing_store_exits_2(tmp_path, capsys):
    assert main(["reference", "--check", str(tmp_path / "none")]) == 2
    assert "not found" in capsys.readouterr().err


def test_reference_without_a_problem_or_a_store_exits_2(capsys):
    assert main(["reference"]) == 2
    assert "--check STORE" in capsys.readouterr().err
