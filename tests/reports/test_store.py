"""Reading stores: a synthetic store builder (used by every report test) and the loader's normalization."""

import numpy as np
import pandas as pd
import pytest

from roverbench.reports import ReportError, load_store
from support.report_store import MULTISTART, PAPER, REFERENCE_COLUMNS, make_store

UNSCOPED = ("the config of the last run (meta.json config_text) cannot be expanded here (ConfigError: config key "
            "'grid': unknown key (known: budget, description, formulation, gradient, iterates, m, memory, n,…): every "
            "stored cell is covered")


def test_store_reads_every_part_and_orders_paper_schemes_first(tmp_path):
    store = load_store(make_store(tmp_path / "s", parts=3))
    # 3 terrains x 3 N x (5 deterministic solvers + SA with 2 seeds) = 63 cells, spread over 3 files
    assert len(store.runs) == 63
    assert store.labels == [*PAPER, MULTISTART]
    assert store.runs["instance"].nunique() == 3
    assert set(store.runs["instance_label"]) == {"gaussian seed 0", "gaussian seed 1", "gaussian seed 2"}
    assert len(store.traces) == 4 * 63 and len(store.iterates) == 5 * 3
    # the synthetic meta.json's config_text is no grid config, so no cell can be told apart from the last run's
    assert store.meta["config_name"] == "synthetic" and store.notes == [UNSCOPED]


def test_missing_reference_columns_become_nan_and_gaps_are_recomputed(tmp_path):
    store = load_store(make_store(tmp_path / "s", reference=False, traces=False, iterates=False, meta=False))
    assert store.runs[REFERENCE_COLUMNS].isna().all().all()
    assert store.traces.empty and store.iterates.empty
    # every row carries its charged count, so a missing grad_cost charges nothing differently and is not noted
    assert set(store.notes) == {"no traces table in the store", "no iterates table in the store",
                                "no meta.json in the store", "the store does not say who found the best-known "
                                "values (an older store): the report names the run holding the least feasible time, "
                                "or the reference when the stored value is lower"}
    runs = make_store(tmp_path / "t")
    raw = pd.read_parquet(runs / "runs")
    raw["gap"] = 99.0   # a wrong stored gap is recomputed from t_ref
    raw.to_parquet(runs / "runs" / "part-0.parquet", index=False)
    row = load_store(runs).runs.query("solver == 'sqp' and terrain_seed == 1 and n == 6").iloc[0]
    # (537.5 * 1.02 - 529) / 529: terrain 1, N = 6, SQP trapped 2 % above the best-known 537.5 s
    assert row["gap"] == pytest.approx((537.5 * 1.02 - 529.0) / 529.0, rel=1e-12)


def test_minimal_columns_are_enough(tmp_path):
    (tmp_path / "runs").mkdir()
    pd.DataFrame({"solver": ["sqp", "sqp"], "n": [6, 6], "status": ["converged", "error"],
                  "mission_time": [519.24, np.nan]}).to_parquet(tmp_path / "runs" / "a.parquet")
    store = load_store(tmp_path)
    assert store.labels == ["sqp"] and store.runs["improvement"].isna().all()
    assert list(store.runs["key"]) == ["row0", "row1"]
    assert store.runs[["reference_time", "max_violation", "max_slope_deg", "ncev"]].isna().all().all()
    assert not store.runs[["uses_reference", "plugin_success", "reference_violated"]].any().any()
    assert store.runs["constraint_mode"].tolist() == ["", ""] and store.runs["problem_class"].tolist() == ["other"] * 2


def test_the_free_formulation_is_a_terrain_of_its_own(tmp_path):
    """The report never pools the formulations: a free row of the same problem is another instance, labelled."""
    (tmp_path / "runs").mkdir()
    pd.DataFrame({"solver": ["sqp", "sqp", "rrtstar"], "n": [6] * 3, "status": ["converged"] * 3,
                  "mission_time": [519.0, 519.2, 510.0], "problem": ["gaussian"] * 3, "terrain_seed": [0] * 3,
                  "problem_params": ['{"seed": 0}'] * 3, "formulation": [None, "free", "free"]}).to_parquet(
        tmp_path / "runs" / "a.parquet")
    runs = load_store(tmp_path).runs
    assert runs["instance"].nunique() == 2 and runs["instance"].iloc[1] == runs["instance"].iloc[2]
    assert runs["instance_label"].tolist() == ["gaussian seed 0", "gaussian seed 0 (free)", "gaussian seed 0 (free)"]


def test_a_solve_is_timed_in_processor_time_where_its_core_was_shared(tmp_path):
    (tmp_path / "runs").mkdir()
    runs = pd.DataFrame({"solver": ["sqp"] * 3, "n": [6] * 3, "status": ["converged"] * 3,
                         "mission_time": [519.0] * 3, "wall_time": [3.0, 1.0, 2.0], "cpu_time": [1.0, 1.2, np.nan]})
    runs.to_parquet(tmp_path / "runs" / "a.parquet")
    # waited 2 s for a core: 1 s; CPU clock ticks past a short wall time: the wall time; no CPU time: the wall time
    assert load_store(tmp_path).runs["total_time"].tolist() == [1.0, 1.0, 2.0]


def test_feasible_is_derived_where_a_store_predates_it(tmp_path):
    (tmp_path / "runs").mkdir()
    pd.DataFrame({"solver": ["sqp"] * 4, "n": [6] * 4, "status": ["converged", "converged", "infeasible", "budget"],
                  "mission_time": [519.0] * 4, "bound_violation": [0.0, 0.2, 0.0, 0.0],
                  "max_violation": [np.nan, 0.0, 0.0, 0.002]}).to_parquet(tmp_path / "runs" / "a.parquet")
    # off the map by 0.2 m, an infeasible status, 2 mm inside a zone (the library allows 1 mm): not feasible
    assert load_store(tmp_path).runs["feasible"].tolist() == [True, False, False, False]


def test_older_statuses_are_read_as_the_new_ones(tmp_path):
    path = make_store(tmp_path / "s", solvers=["sqp", "sa"], ns=[6], terrain_seeds=[0], traces=False, iterates=False)
    raw = pd.read_parquet(path / "runs")
    raw["status"] = ["ok", "failed", "timeout"]
    raw.to_parquet(path / "runs" / "part-0.parquet", index=False)
    store = load_store(path)
    assert store.runs["status"].tolist() == ["converged", "budget", "timeout"]
    assert ("older statuses read as the new ones: failed → budget (1 cell(s)), ok → converged (1 cell(s))"
            in store.notes)


def test_gradient_modes_get_distinct_labels(tmp_path):
    path = make_store(tmp_path / "s", solvers=["quasi-newton"], ns=[6], terrain_seeds=[0])
    raw = pd.read_parquet(path / "runs")
    fd = raw.assign(gradient="fd", key=raw["key"] + "|fd")
    pd.concat([raw, fd]).to_parquet(path / "runs" / "part-0.parquet", index=False)
    assert load_store(path).labels == ["quasi-newton", "quasi-newton [fd]"]


def test_repeated_keys_keep_the_latest_row(tmp_path):
    path = make_store(tmp_path / "s", solvers=["sqp"], ns=[6], terrain_seeds=[0], traces=False, iterates=False)
    raw = pd.read_parquet(path / "runs")
    newer = raw.assign(mission_time=500.0, started_at=pd.Timestamp("2026-12-13T11:00:00", tz="UTC"))
    newer.to_parquet(path / "runs" / "part-1.parquet", index=False)
    store = load_store(path)
    assert len(store.runs) == 1 and store.runs["mission_time"].iloc[0] == 500.0
    assert store.notes[0] == "1 repeated cell row(s) dropped (kept the latest per key)"


def test_bad_stores_are_rejected_with_a_named_problem(tmp_path):
    with pytest.raises(FileNotFoundError, match="no runs table"):
        load_store(tmp_path)
    (tmp_path / "runs").mkdir()
    with pytest.raises(ReportError, match="has no rows"):
        load_store(tmp_path)
    pd.DataFrame({"solver": ["sqp"], "n": [6]}).to_parquet(tmp_path / "runs" / "a.parquet")
    with pytest.raises(ReportError, match="lacks column.*status, mission_time"):
        load_store(tmp_path)


def test_a_store_of_both_formulations_splits_into_one_per_formulation(tmp_path):
    """The profiles and ECDFs are drawn per formulation (sections/formulations.py): each part holds its own rows,
    traces and solver labels; a store of one formulation is not split."""
    from roverbench.reports.sections import formulations

    (tmp_path / "runs").mkdir()
    pd.DataFrame({"key": ["a", "b", "c"], "solver": ["sqp", "sqp", "rrtstar"], "n": [6] * 3,
                  "status": ["converged"] * 3, "mission_time": [519.0, 519.2, 510.0],
                  "formulation": [None, "free", "free"]}).to_parquet(tmp_path / "runs" / "a.parquet")
    parts = formulations.split(load_store(tmp_path))
    assert parts["waypoints"].runs["key"].tolist() == ["a"] and parts["waypoints"].labels == ["sqp"]
    assert parts["free"].runs["key"].tolist() == ["b", "c"] and parts["free"].labels == ["sqp", "rrtstar"]
    assert formulations.split(parts["free"]) == {}
