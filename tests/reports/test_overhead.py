"""The Fig. 5 companion: time per evaluation split into the objective's part and the solver's own."""
import json

import pandas as pd
import pytest

import roverbench.reports.build as report_build
from roverbench.bench.cell.solve import solve_one
from roverbench.reports import Options, build_report, load_store
from roverbench.reports.sections.overhead import artifacts, per_evaluation, summary
from roverbench.reports.style import solver_colors
from support.report_store import install_fake_problems, make_store

SHARE = {"sqp": 0.9, "sa": 0.5}       # objective time / wall time written into the synthetic store


def with_objective_time(path):
    """Give every runs row an objective time, SHARE (default 0.25) of its wall time."""
    part = path / "runs" / "part-0.parquet"
    runs = pd.read_parquet(part)
    runs["objective_time"] = runs["wall_time"] * runs["solver"].map(SHARE).fillna(0.25)
    runs.to_parquet(part, index=False)
    return path


def test_each_solver_splits_its_time_per_charged_evaluation(tmp_path):
    store = load_store(with_objective_time(make_store(tmp_path / "s", solvers=["sqp", "sa"], ns=[6])))
    per_run = per_evaluation(store.runs, g=1.5)
    row = store.runs.iloc[0]
    first = per_run.loc[store.runs.index[0]]
    assert first["evals"] == row["nfev"] + 1.5 * row["ngev"]
    assert first["total_us"] == pytest.approx(row["wall_time"] / first["evals"] * 1e6)
    assert first["objective_us"] + first["solver_us"] == pytest.approx(first["total_us"])
    table = summary(per_run, store.labels).set_index("solver")
    assert table.loc["sqp", "share"] == pytest.approx(0.9) and table.loc["sa", "share"] == pytest.approx(0.5)
    assert list(table.index) == ["sqp", "sa"] and table.loc["sa", "runs"] == 2 * 3


def test_the_report_shows_it_only_when_the_store_has_objective_times(full_report, tmp_path, monkeypatch):
    # the full synthetic store has no objective_time column
    assert "overhead" not in full_report.artifacts and not list(full_report.out.glob("overhead.*"))
    install_fake_problems(monkeypatch)
    monkeypatch.setattr(report_build, "FIGURES", ())   # its own artifact; the other figures play no part
    path = make_store(tmp_path / "s", solvers=["sqp", "sa"], ns=[6])
    out = tmp_path / "out"
    build_report(with_objective_time(path), out, Options(paths_n=6))
    assert all((out / f"overhead.{ext}").is_file() for ext in ("png", "svg", "csv", "md"))
    assert 'id="overhead"' in (out / "index.html").read_text()
    assert "overhead" in [a["name"] for a in json.loads((out / "report.json").read_text())["artifacts"]]
    assert pd.read_csv(out / "overhead.csv")["solver"].tolist() == ["sqp", "sa"]


def test_a_store_without_objective_times_gets_no_artifact(tmp_path):
    store = load_store(make_store(tmp_path / "s", solvers=["sqp"], ns=[6]))
    assert artifacts(store, Options(), solver_colors(store.labels), tmp_path) == []


def test_rows_carry_the_objective_time_the_harness_measured(small_default_problem):
    out = solve_one(small_default_problem, "sqp", budget=60)
    assert 0 < out.objective_time < out.wall_time

    class Cell:
        def __getattr__(self, name):
            return None
    assert out.to_row(Cell(), "hash")["objective_time"] == out.objective_time
