"""Problem classes, the model error table, the findings block, the gap figure's data and readable axes."""
import json

import pandas as pd
import pytest

import roverbench.reports.build as report_build
from roverbench.reports import Options, build_report, load_store
from roverbench.reports.sections.class_sections import class_table
from roverbench.reports.sections.fig_gap import gap_table
from roverbench.reports.sections.fig_paths import draw_zones
from roverbench.reports.sections.findings import findings
from roverbench.reports.sections.model_error import artifacts as model_error
from roverbench.reports.style import log_ticks, plt
from support.report_store import MULTISTART, PAPER, install_fake_problems, make_store

ZONES = [{"circle": [2500.0, 1250.0, 200.0]}, {"polygon": [[1000.0, 1000.0], [1400.0, 1000.0], [1200.0, 1400.0]]}]
MIXED = {0: ("gaussian", {"seed": 0}), 1: ("craters", {"seed": 1}), 2: ("gaussian", {"seed": 2, "zones": ZONES}),
         3: ("jacksboro", {})}
MODELS = {0: {"seed": 0}, 1: {"seed": 0, "vehicle": {"model": "exact"}},
          2: {"seed": 0, "vehicle": {"model": "slope-limited", "theta_max_deg": 8.0}}}


def model_store(path):
    return make_store(path, terrain_seeds=(0, 1, 2), problem_of=lambda ts: ("gaussian", MODELS[ts]), traces=False,
                      iterates=False)


def mixed_store(path, **kw):
    return make_store(path, terrain_seeds=(0, 1, 2, 3), problem_of=MIXED.get, traces=False, iterates=False, **kw)


def test_classes_models_and_labels_come_from_problem_and_params(tmp_path):
    runs = load_store(mixed_store(tmp_path / "s")).runs.drop_duplicates("instance")
    assert runs["problem_class"].tolist() == ["smooth", "rugged", "constrained", "real"]
    assert runs["instance_label"].tolist() == ["gaussian seed 0", "craters seed 1", "gaussian seed 2 + 2 zones",
                                               "jacksboro"]
    models = load_store(model_store(tmp_path / "m")).runs.drop_duplicates("instance")
    assert models["vehicle_model"].tolist() == ["seed", "exact", "slope-limited"]
    assert models["instance_label"].tolist() == ["gaussian seed 0", "gaussian seed 0 [exact]",
                                                 "gaussian seed 0 [slope-limited]"]
    assert models["terrain"].nunique() == 1


def test_constrained_class_counts_infeasible_results_as_failures(tmp_path):
    store = load_store(mixed_store(tmp_path / "s", failed={("quasi-newton", 2, 6, 0): "infeasible"}))
    class_table(store, "constrained", Options(), tmp_path)
    raw = pd.read_csv(tmp_path / "class_constrained.csv").set_index("solver")
    # terrain 2 at N = 3, 6, 10: quasi-newton's N = 6 point enters a zone by 3 m
    assert raw.loc["quasi-newton", ["cells", "feasible", "success"]].tolist() == [3, 2, 2]
    assert raw.loc["quasi-newton", "max_violation_worst"] == 3.0
    # sa: seed 0 at f_L, seed 1 0.4 % above (fails τ = 1e-3 of f(x0) − f_L ≈ 23.5 s): median 0.2 %, worst 0.4 %
    assert raw.loc["sa", ["cells", "feasible", "success"]].tolist() == [6, 6, 3]
    assert raw.loc["sa", ["gap_median_pct", "gap_worst_pct"]].tolist() == pytest.approx([0.2, 0.4])
    md = (tmp_path / "class_constrained.md").read_text()
    assert "| quasi-newton | 3 | 2/3 (67 %) | 2/3 (67 %) | 0.00 | 0.00 | 3.000 | – |" in md
    rugged = class_table(store, "rugged", Options(), tmp_path)
    assert "| sqp | 3 | 3/3 (100 %) | 0/3 (0 %) | 2.00 | 2.00 |" in (tmp_path / "class_rugged.md").read_text()
    assert "1 terrain(s), N = 3, 6, 10" in rugged.caption


def test_every_class_gets_a_section_with_its_paths(tmp_path, monkeypatch):
    calls = []
    install_fake_problems(monkeypatch, calls)
    monkeypatch.setattr(report_build, "FIGURES", ())   # the class sections draw their own paths; the rest: below
    arts = {a.name: a for a in build_report(mixed_store(tmp_path / "s"), tmp_path / "out")}
    for cls in ("smooth", "rugged", "constrained", "real"):
        assert (tmp_path / "out" / f"class_{cls}.md").is_file(), cls
    assert "paths_smooth" not in arts               # fig2 draws that terrain and N already
    assert [arts[f"paths_{c}"].files for c in ("rugged", "constrained", "real")] == [
        [f"paths_{c}.png", f"paths_{c}.svg"] for c in ("rugged", "constrained", "real")]
    assert ("gaussian", 6, {"seed": 2, "zones": ZONES, "m": 1000}) in calls
    assert "model_error" not in arts                # one vehicle model: no model table
    page = (tmp_path / "out" / "index.html").read_text()
    assert "Keep-out zones (any terrain with zones): every solver" in page


@pytest.mark.slow
def test_the_whole_report_of_every_class(tmp_path, monkeypatch):
    """Every figure on the four classes' store (fast: the class sections above, every figure of one class in
    test_figures.py)."""
    install_fake_problems(monkeypatch)
    arts = {a.name: a for a in build_report(mixed_store(tmp_path / "s"), tmp_path / "out")}
    drawn = ["fig2_paths", "fig4_improvement_vs_n", "fig5_time_vs_n", "fig_gap_vs_n", "profiles", "data_profiles",
             "runtime_ecdf", "paths_rugged", "paths_constrained", "paths_real"]
    for name in drawn:
        assert (tmp_path / "out" / f"{name}.png").stat().st_size > 10_000, (name, arts[name].note)
    assert arts["convergence"].skipped and arts["fig3_iterations"].skipped         # the store has no traces


def test_zones_are_drawn_as_circles_and_polygons():
    fig, ax = plt.subplots()
    draw_zones(ax, ZONES)
    circle, triangle = ax.patches
    assert circle.get_radius() == 200.0 and circle.center == (2500.0, 1250.0)
    assert triangle.get_xy()[:3].tolist() == ZONES[1]["polygon"]
    assert ax.get_legend_handles_labels()[1] == ["keep-out zone"]          # one legend entry for all zones
    plt.close(fig)


def test_model_error_evaluates_the_seed_path_under_the_other_models(tmp_path, monkeypatch):
    calls = []
    install_fake_problems(monkeypatch, calls)
    store = load_store(model_store(tmp_path / "s"))
    [art] = model_error(store, Options(), tmp_path)
    raw = pd.read_csv(tmp_path / "model_error.csv").set_index("n")
    # N = 6: best seed 518.5 s (terrain 0), exact 537.5 s (terrain 1), slope-limited 556.5 s (terrain 2)
    assert raw.loc[6, ["best_seed", "best_exact", "best_slope-limited"]].tolist() == [518.5, 537.5, 556.5]
    assert raw.loc[6, "diff_exact_pct"] == pytest.approx(19 / 518.5 * 100)
    # the fake problem: any path takes 600 s under exact, 650 s (infeasible) under slope-limited
    assert raw.loc[6, "seed_path_under_exact"] == 600.0
    assert raw.loc[6, "seed_error_vs_exact_pct"] == pytest.approx((518.5 - 600) / 600 * 100)
    assert raw.loc[6, "exact_optimum_differs"] and not raw.loc[6, "slope-limited_optimum_differs"]
    assert ("gaussian", 6, {"seed": 0, "vehicle": {"model": "exact"}, "m": 1000}) in calls
    md = (tmp_path / "model_error.md").read_text()
    assert "| gaussian seed 0 | 6 | 518.50 | 537.50 | 556.50 | 0.10 | 3.66 | 600.00 | -13.58 | 0.30 |" \
        " yes, 10.42 % faster | 7.33 | 650.00 (infeasible) | -20.23 | 0.20 | – |" in md
    assert raw.loc[6, ["seed_path_max_dv_seed", "seed_path_max_dv_exact"]].tolist() == [0.1, 0.3]
    assert art.title == "Model error: seed vs exact vs slope-limited"
    [line] = [f for f in findings(store, Options())[1] if f.startswith("Vehicle models")][:1]
    assert line == ("Vehicle models: the best exact mission time differs from the best seed one by a median of 3.7 % "
                    "(from 3.7 to 3.7 %) over 3 terrain and N pairs.")


def test_findings_name_the_misses_success_and_speed(tmp_path):
    store = load_store(make_store(tmp_path / "s", traces=False, iterates=False))
    warnings, lines = findings(store, Options())
    assert warnings == []
    assert lines == [
        "At N = 6 waypoints, interior-point, sqp, active-set and quasi-newton end more than 0.1 % slower than the best "
        "path known (the fastest path with that many waypoints any run, or the polish of the reference path, found "
        "there) on 1 of 3 terrain(s): gaussian seed 1 (+2.0 %).",
        "At N = 6 waypoints, sa ends more than 0.1 % slower than the best path known on 2 of 3 terrain(s): gaussian "
        "seed 1 (+2.0 %), gaussian seed 2 (+0.20 %).",
        f"At N = 6 waypoints, {MULTISTART} reaches the best path known on every terrain.",
        "Success rate over every terrain and N (a run succeeds when it ends at a feasible path that closes all but "
        "0.1 % of the gap between its start and the best path known; an infeasible, failed or timed-out run fails): "
        f"{MULTISTART} 100 %, interior-point 67 %, sqp 67 %, active-set 67 %, quasi-newton 67 %, sa 50 %.",
        # sa per terrain over N 3, 6, 10 and seeds 0, 1: 6/6, 0/6 (the trap), 3/6 (seed 1 0.4 % above f_L)
        "sa's success rate depends on the terrain (each over its N and seeds): 0 % on gaussian seed 1, 100 % on "
        "gaussian seed 0 (the success-by-terrain table has every solver and terrain).",
        "Speed at N = 6 waypoints (median computation time per solve, in processor time where a worker shared its "
        "core): quasi-newton is the fastest at 0.10 s; the others take active-set 2.0×, sqp 3.0×, interior-point "
        f"4.0×, {MULTISTART} 8.0×, sa 20× as long."]
    zoned = load_store(mixed_store(tmp_path / "z", failed={("quasi-newton", 2, 6, 0): "infeasible"}))
    assert findings(zoned, Options())[1][-1] == (
        "With keep-out zones (21 runs), the share of runs ending at a path outside every zone: interior-point 100 %, "
        f"sqp 100 %, active-set 100 %, sa 100 %, {MULTISTART} 100 %, quasi-newton 67 %.")


def test_a_wrong_reference_is_a_red_warning_at_the_top(tmp_path, monkeypatch):
    install_fake_problems(monkeypatch)
    monkeypatch.setattr(report_build, "FIGURES", ())          # the warning comes from the runs, not from any figure
    path = make_store(tmp_path / "s", solvers=["sqp", MULTISTART], traces=False, iterates=False)
    raw = pd.read_parquet(path / "runs")
    raw.loc[raw["terrain_seed"] == 0, "t_ref"] = 600.0                 # above every feasible time found there
    raw["reference_violated"] = raw["terrain_seed"] == 2                 # flagged by the harness
    raw.to_parquet(path / "runs" / "part-0.parquet", index=False)
    build_report(path, tmp_path / "out")
    page = (tmp_path / "out" / "index.html").read_text()
    assert page.index('class="warning"') < page.index('id="findings"')
    assert "The continuous reference is wrong on 2 terrain(s): gaussian seed 0 and gaussian seed 2." in page
    assert json.loads((tmp_path / "out" / "report.json").read_text())["warnings"][0].startswith("The continuous")


def test_gap_figure_data_has_every_terrain_and_the_share_reaching(tmp_path):
    store = load_store(make_store(tmp_path / "s", traces=False, iterates=False))
    table = gap_table(store, 1e-3).set_index(["solver", "n", "terrain"])
    assert table.loc[("sqp", 6, "gaussian seed 1"), ["gap_pct", "runs", "reached"]].tolist() == \
        pytest.approx([2.0, 1, 0])
    # sa on terrain 2: seeds at 0 and 0.4 %: median 0.2 %, one of two runs within τ
    assert table.loc[("sa", 6, "gaussian seed 2"), ["gap_pct", "runs", "reached"]].tolist() == \
        pytest.approx([0.2, 2, 1])
    assert table.loc[("sqp", 6, "gaussian seed 0"), "f_l_vs_t_ref_pct"] == pytest.approx((518.5 / 510 - 1) * 100)
    assert len(table) == 3 * 3 * (len(PAPER) + 1)


@pytest.mark.parametrize("limits, expected", [((0.05, 5.0), [0.05, 0.1, 0.2, 0.5, 1, 2, 5]),
                                              ((510.0, 540.0), [510, 515, 520, 525, 530, 535, 540])])
def test_log_axes_carry_several_plain_labels(limits, expected):
    fig, ax = plt.subplots()
    ax.set_yscale("log")
    ax.set_ylim(*limits)
    log_ticks(ax)
    ticks = ax.get_yticks()
    assert [float(t) for t in ticks] == pytest.approx(expected, rel=0.02) and ax.get_ylim() == limits
    labels = [ax.yaxis.get_major_formatter()(t, 0) for t in ticks]
    assert all("e" not in label and "$" not in label for label in labels)
    plt.close(fig)


def test_a_solver_absent_from_a_class_keeps_its_row(tmp_path):
    path = mixed_store(tmp_path / "s", solvers=["sqp", MULTISTART])
    raw = pd.read_parquet(path / "runs")
    raw[~((raw["solver"] == MULTISTART) & (raw["problem"] == "craters"))].to_parquet(
        path / "runs" / "part-0.parquet", index=False)
    art = class_table(load_store(path), "rugged", Options(), tmp_path)
    assert f"| {MULTISTART} | not run on this class |" in (tmp_path / "class_rugged.md").read_text()
    assert art.note == f"{MULTISTART} did not run on this class"
