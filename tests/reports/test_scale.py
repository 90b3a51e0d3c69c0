"""The scale section: exponents of time against N, M and map size recovered from runs that follow a known power
law, and no section where only N varies."""
import numpy as np
import pandas as pd
import pytest

from roverbench.reports import Options, load_store
from roverbench.reports.sections.scale import artifacts, exponents, map_nodes, scale_runs
from roverbench.reports.style import solver_colors
from support.report_store import cell_rows, make_store
from support.stores import write_store

MAPS = {0: {"seed": 0, "size_x": 5000.0, "size_y": 2500.0, "cell": 25.0},      # 201 x 101 nodes
        1: {"seed": 0, "size_x": 20000.0, "size_y": 10000.0, "cell": 10.0}}    # 2001 x 1001 nodes
LAW = {"sqp": (1.5, 1.0, 0.1), "quasi-newton": (1.0, 0.9, 0.0)}     # wall ~ N^a M^b nodes^c


def scale_store(path):
    """Runs whose wall time is exactly 1e-7 N^a M^b nodes^c and whose charged evaluations are 100 N."""
    base = cell_rows(list(LAW), [3, 10, 30, 100], [0, 1], {}, lambda ts: ("gaussian", MAPS[ts]))
    runs = []
    for m in (1000, 3000, 10000):
        copy = base.assign(m=m, key=base["key"] + f"|m={m}")
        nodes = np.array([map_nodes(p) for p in copy["problem_params"]])
        a, b, c = (copy["solver"].map(lambda s, i=i: LAW[s][i]) for i in range(3))
        copy["wall_time"] = 1e-7 * copy["n"] ** a * m ** b * nodes ** c
        copy["charged"] = 100.0 * copy["n"]
        runs.append(copy)
    return write_store(path, pd.concat(runs, ignore_index=True))


def test_a_maps_nodes_come_from_its_size_and_cell():
    assert map_nodes('{"size_x": 20000.0, "size_y": 10000.0, "cell": 5.0}') == 4001 * 2001
    assert np.isnan(map_nodes('{"path": "dem.npz"}'))


def test_the_fitted_exponents_are_the_power_law_the_runs_follow(tmp_path):
    store = load_store(scale_store(tmp_path / "s"))
    table, axes = exponents(scale_runs(store.runs, g=1.5), store.labels)
    assert axes == ["n", "m", "nodes"]
    for solver, (a, b, c) in LAW.items():
        row = table.set_index("solver").loc[solver]
        assert [row["wall_vs_n"], row["wall_vs_m"], row["wall_vs_nodes"]] == pytest.approx([a, b, c], abs=1e-9)
        # per evaluation: divided by 100 N
        assert [row["per_eval_us_vs_n"], row["per_eval_us_vs_m"]] == pytest.approx([a - 1, b], abs=1e-9)
    (tmp_path / "out").mkdir()
    [artifact] = artifacts(store, Options(), solver_colors(store.labels), tmp_path / "out")
    assert {f.rsplit(".", 1)[1] for f in map(str, artifact.files)} >= {"png", "csv", "md"}
    shown = pd.read_csv(tmp_path / "out" / "scale.csv").set_index("solver")
    assert shown.loc["sqp", "wall_vs_m"] == pytest.approx(1.0)
    # no failures in this store; the slowest sqp solve is the law at N = 100, M = 10000 on the larger map
    assert shown.loc["sqp", "failed"] == 0
    assert shown.loc["sqp", "slowest"] == pytest.approx(1e-7 * 100 ** 1.5 * 10000 * (2001 * 1001) ** 0.1)


def test_a_store_where_only_n_varies_has_no_scale_section(tmp_path):
    store = load_store(make_store(tmp_path / "s", solvers=["sqp"], ns=[3, 6]))
    assert artifacts(store, Options(), solver_colors(store.labels), tmp_path) == []
