"""The whole report on synthetic stores: every fixed name, and the degraded stores the harness can write."""
import json
import re

import numpy as np
import pandas as pd
import pytest

import roverbench.reports.build as report_build
from roverbench.reports import Options, build_report, load_store
from roverbench.reports.sections import convergence, fig_paths, profiles
from roverbench.reports.sections import fig_gap as fig_gap_module
from roverbench.reports.sections.fig_gap import fig_gap
from roverbench.reports.sections.fig_paths import fig2, fig3, improving
from roverbench.reports.sections.fig_vs_n import fig4, fig5
from roverbench.reports.style import DPI, mark_failures, plt, solver_colors
from support.report_store import MULTISTART, install_fake_problems, make_store

FIGURES = ["fig2_paths", "fig3_iterations", "fig4_improvement_vs_n", "fig5_time_vs_n", "fig_gap_vs_n",
           "convergence", "profiles", "data_profiles", "runtime_ecdf"]
TABLES = ["table2", "success_by_terrain", "best_known_check", "targets", "status_counts", "class_smooth"]


def by_name(artifacts):
    return {a.name: a for a in artifacts}


def asserted_figures(*makers):
    """Parameters of a degraded-store test: in every run, only the figures it asserts on (the tables, class
    sections and page are always built); in CI's slow run, every figure (None)."""
    return pytest.mark.parametrize("makers", [pytest.param(makers, id="asserted"),
                                              pytest.param(None, id="every-figure", marks=pytest.mark.slow)])


def only(monkeypatch, makers):
    if makers is not None:
        monkeypatch.setattr(report_build, "FIGURES", makers)


def test_full_store_writes_every_fixed_name(full_report):
    arts, out = full_report.artifacts, full_report.out
    for name in FIGURES:
        assert (out / f"{name}.png").stat().st_size > 10_000 and (out / f"{name}.svg").is_file(), name
        assert not arts[name].note, (name, arts[name].note)
    for name in TABLES:
        assert (out / f"{name}.csv").is_file() and (out / f"{name}.md").is_file(), name
    # one class (smooth): its paths would be fig2's terrain and N again, so they are not drawn twice
    assert "paths_smooth" not in arts and "are in fig2_paths" in arts["class_smooth"].caption
    # fig2 rebuilds terrain 0 at N = 6 and fig3 its quasi-Newton cell at N = 10, with the stored params and m
    assert full_report.calls == [("gaussian", 6, {"seed": 0, "m": 1000}), ("gaussian", 10, {"seed": 0, "m": 1000})]
    page = (out / "index.html").read_text()
    assert all(f'src="{name}.png"' in page for name in FIGURES)
    assert "deadbeef" in page and "config_text" in page and "http" not in page and "issue" not in page.lower()
    assert page.index('id="findings"') < page.index('id="run"') and 'class="warning"' not in page
    assert "<td>62.11</td>" in page and "62.1074" not in page          # meta floats rounded in the run table
    manifest = json.loads((out / "report.json").read_text())
    assert [a["name"] for a in manifest["artifacts"]] == TABLES + FIGURES
    # the one note: the synthetic config_text is no grid config, so every stored cell is covered
    assert len(manifest["notes"]) == 1 and manifest["notes"][0].startswith("the config of the last run (meta.json "
                                                                          "config_text) cannot be expanded here")
    assert manifest["warnings"] == [] and len(manifest["findings"]) == 6   # test_sections has their text


def test_the_svg_has_the_png_s_bounding_box(full_report):
    """One tight box serves both formats: the SVG [pt] has the PNG's size [px at DPI]."""
    from PIL import Image
    for name in FIGURES:
        width, height = Image.open(full_report.out / f"{name}.png").size
        head = re.search(r'<svg[^>]*width="([0-9.]+)pt" height="([0-9.]+)pt"',
                         (full_report.out / f"{name}.svg").read_text())
        assert head, name
        assert float(head.group(1)) * DPI / 72 == pytest.approx(width, abs=1.0), name
        assert float(head.group(2)) * DPI / 72 == pytest.approx(height, abs=1.0), name


@asserted_figures(fig2, fig3, fig4, fig5, fig_gap, convergence.figure, profiles.figure)
def test_one_solver_one_n(tmp_path, monkeypatch, makers):
    install_fake_problems(monkeypatch)
    only(monkeypatch, makers)
    store = make_store(tmp_path / "s", solvers=["sqp"], ns=[6], terrain_seeds=[3], traces=True, iterates=True)
    arts = by_name(build_report(store, tmp_path / "out", Options(paths_n=6)))
    assert arts["fig3_iterations"].skipped and "no iterates" in arts["fig3_iterations"].note
    for name in ["fig2_paths", "fig4_improvement_vs_n", "fig5_time_vs_n", "fig_gap_vs_n", "convergence",
                 "profiles"]:
        assert not arts[name].skipped, name
    assert pd.read_csv(tmp_path / "out" / "table2.csv")["solver"].tolist() == ["sqp"]


def test_failed_cells_are_marked_not_dropped(tmp_path, monkeypatch):
    install_fake_problems(monkeypatch)
    failed = {("sqp", 0, 6, 0): "error", ("sa", 0, 6, 1): "timeout", ("active-set", 0, 6, 0): "infeasible",
              ("interior-point", 0, 6, 0): "budget"}
    store = load_store(make_store(tmp_path / "s", failed=failed))
    # fig2 as build_report makes it (the whole report on these cells: test_the_whole_report_builds_with_failed_cells)
    assert fig2(store, Options(), solver_colors(store.labels), tmp_path).note == "no path for: sqp (error)"
    fig, ax = plt.subplots()
    cells = store.runs[store.runs["n"] == 6]
    # three failed cells (running out of budget is no failure): the infeasible one at its value, the error and
    # timeout ones on the bottom edge
    assert mark_failures(ax, cells, "mission_time", "C0") == 3
    at_value, on_edge = ax.collections
    assert len(at_value.get_offsets()) == 1 and len(on_edge.get_offsets()) == 2
    assert np.allclose(on_edge.get_offsets()[:, 1], 0.02)
    plt.close(fig)


@pytest.mark.slow
def test_the_whole_report_builds_with_failed_cells(tmp_path, monkeypatch):
    """Every figure and table over failed cells among good ones (fast: fig2 and mark_failures above, the all-failed
    store in test_store_where_every_cell_failed)."""
    install_fake_problems(monkeypatch)
    failed = {("sqp", 0, 6, 0): "error", ("sa", 0, 6, 1): "timeout", ("active-set", 0, 6, 0): "infeasible",
              ("interior-point", 0, 6, 0): "budget"}
    arts = by_name(build_report(make_store(tmp_path / "s", failed=failed), tmp_path / "out"))
    assert arts["fig2_paths"].note == "no path for: sqp (error)"
    assert all(not arts[name].skipped for name in FIGURES), [name for name in FIGURES if arts[name].skipped]


@asserted_figures(fig2, fig3, fig4, fig_gap, convergence.figure, profiles.figure)
def test_store_without_traces_iterates_reference_or_meta(full_report, tmp_path, monkeypatch, makers):
    install_fake_problems(monkeypatch)
    only(monkeypatch, makers)
    out = full_report.copy_to(tmp_path / "out")          # a full store's report is there before
    assert (out / "convergence.png").is_file() and (out / "fig3_iterations.png").is_file()
    bare = make_store(tmp_path / "bare", traces=False, iterates=False, reference=False, meta=False)
    arts = by_name(build_report(bare, out))
    for name in ["convergence", "fig3_iterations"]:
        assert arts[name].skipped and not (out / f"{name}.png").exists(), name   # stale files are removed
    assert "no t_ref" in arts["fig4_improvement_vs_n"].note
    # without best_known_n f_L is the best any solver found: the gap figure still shows every terrain
    gaps = pd.read_csv(out / "fig_gap_vs_n.csv")
    assert gaps["f_l_vs_t_ref_pct"].isna().all()
    assert gaps.query("solver == 'sqp' and n == 6")["gap_pct"].tolist() == pytest.approx([0.0, 2.0, 0.0])
    assert not arts["profiles"].skipped and not arts["fig2_paths"].skipped
    page = (out / "index.html").read_text()
    assert "the store has no meta.json" in page and "skipped: the store has no traces" in page


def test_terrain_that_cannot_be_rebuilt_skips_only_the_path_figures(tmp_path, monkeypatch):
    from roverbench import problems

    def broken(source, n, **params):
        raise problems.ProblemError("terrain file moved.npz not found")
    monkeypatch.setattr(problems, "make", broken, raising=False)
    # the path figures and one that draws no terrain (none of the others rebuilds one: they all draw in
    # test_full_store_writes_every_fixed_name)
    monkeypatch.setattr(report_build, "FIGURES", (fig2, fig3, fig4))
    arts = by_name(build_report(make_store(tmp_path / "s", solvers=["quasi-newton", MULTISTART]), tmp_path / "o"))
    assert arts["fig2_paths"].skipped and "ProblemError: terrain file moved.npz not found" in arts["fig2_paths"].note
    assert arts["fig3_iterations"].skipped
    assert not arts["fig4_improvement_vs_n"].skipped


@pytest.mark.parametrize("module, make", [(fig_paths, fig2), (fig_gap_module, fig_gap)], ids=["fig2", "fig_gap"])
def test_save_writes_the_png_that_savefig_tight_writes(full_report, tmp_path, monkeypatch, module, make):
    """The one tight box style.save finds without a layout draw: fig2 (filled contours, colour bar, equal aspect,
    legend under the axes) and the gap figure (panels with twin axes, annotations, a legend under the figure, a
    footnote above it) crop exactly as matplotlib's own "tight" does, byte for byte."""
    install_fake_problems(monkeypatch)

    def tight(fig, out, name):
        fig.savefig(out / f"{name}.png", dpi=DPI, bbox_inches="tight", metadata={"Software": None})
        plt.close(fig)
        return [f"{name}.png"]
    monkeypatch.setattr(module, "save", tight)
    store = load_store(full_report.store)
    [png] = make(store, Options(), solver_colors(store.labels), tmp_path).files[:1]
    assert (tmp_path / png).read_bytes() == (full_report.out / png).read_bytes()


def test_fig3_draws_only_improving_iterates():
    rows = pd.DataFrame({"iteration": range(6), "mission_time": [540.0, 545.0, 530.0, 530.0, 520.0, 525.0]})
    assert improving(rows)["iteration"].tolist() == [0, 2, 4]


def test_fig2_on_a_real_problem_with_a_zone(tmp_path):
    from roverbench import problems
    zones = [{"circle": [2500.0, 1400.0, 150.0]}]
    p = problems.make("gaussian", n=6, seed=0, zones=zones)
    path = make_store(tmp_path / "s", solvers=["sqp"], ns=[6], terrain_seeds=[0], traces=False, iterates=False,
                      problem_of=lambda ts: ("gaussian", {"seed": ts, "zones": zones}))
    raw = pd.read_parquet(path / "runs").assign(y=[list(p.straight_line() + 100.0)])
    raw.to_parquet(path / "runs" / "part-0.parquet", index=False)
    store = load_store(path)
    art = fig2(store, Options(), solver_colors(store.labels), tmp_path)
    assert art.files == ["fig2_paths.png", "fig2_paths.svg"] and not art.note
    # the real terrain grid (201 x 101 nodes at 25 m) is drawn as filled contours, the zone as a hatched circle
    assert (tmp_path / "fig2_paths.png").stat().st_size > 50_000
    assert "gaussian seed 0 + 1 zone, N = 6" in (tmp_path / "fig2_paths.svg").read_text()


def test_model_error_on_the_real_problem_library(tmp_path):
    import roverbench
    from roverbench.reports.sections.model_error import artifacts
    y = roverbench.make("gaussian", n=4, seed=0).straight_line() + 80.0
    try:
        exact = roverbench.make("gaussian", n=4, seed=0, vehicle={"model": "exact"}).mission_time(y)
    except roverbench.ProblemError as exc:
        pytest.skip(f"the exact vehicle model is not available: {exc}")
    models = {0: {"seed": 0}, 1: {"seed": 0, "vehicle": {"model": "exact"}}}
    path = make_store(tmp_path / "s", solvers=["sqp"], ns=[4], terrain_seeds=[0, 1], traces=False, iterates=False,
                      problem_of=lambda ts: ("gaussian", models[ts]))
    raw = pd.read_parquet(path / "runs").assign(y=[list(y)] * 2)
    raw.to_parquet(path / "runs" / "part-0.parquet", index=False)
    artifacts(load_store(path), Options(), tmp_path)
    # the stored seed path, evaluated by the problem library under the exact model
    table = pd.read_csv(tmp_path / "model_error.csv")
    assert table["seed_path_under_exact"].tolist() == [pytest.approx(exact)]
    problem = roverbench.make("gaussian", n=4, seed=0, vehicle={"model": "exact"})
    assert table["seed_path_max_dv_exact"].tolist() == [pytest.approx(np.max(np.abs(problem.speeds(y) / 10.0 - 1)))]


@asserted_figures(fig2, fig_gap, profiles.figure)
def test_store_where_every_cell_failed(tmp_path, monkeypatch, makers):
    install_fake_problems(monkeypatch)
    only(monkeypatch, makers)
    failed = {("sqp", 0, 6, 0): "error", ("sa", 0, 6, 0): "timeout", ("sa", 0, 6, 1): "error"}
    arts = by_name(build_report(make_store(tmp_path / "s", solvers=["sqp", "sa"], ns=[6], terrain_seeds=[0],
                                           failed=failed), tmp_path / "r"))
    assert arts["fig2_paths"].note == "no path for: sqp (error), sa (timeout)"
    assert arts["fig_gap_vs_n"].skipped and "no cell has a feasible mission time" in arts["fig_gap_vs_n"].note
    assert not arts["table2"].note                         # t_ref is there; only the cells have no value
    assert pd.read_csv(tmp_path / "r" / "profiles.csv")["solved"].tolist() == [0.0] * 4
    assert "| gaussian seed 0 | 518.50 | the polish of the reference path | no feasible result (error) | no feasible " \
        "result (error, timeout) | 0 of 2 reached | 0 of 2 reached |" in (tmp_path / "r" / "best_known_check.md"
                                                                          ).read_text()


def test_fig4_keeps_its_axis_to_the_curves_when_one_terrain_limit_is_far_above():
    """Three terrains whose straight − t_ref is 10, 12 and 165 s, improvements of 8–11 s: the axis ends just above
    the median limit (12 s), the 165 s line is counted as above it, and the curves keep the height."""
    from roverbench.reports.sections.fig_vs_n import continuous_limit

    runs = pd.DataFrame({"n": [4, 4, 4], "instance": ["a", "b", "c"], "straight_time": [600.0, 612.0, 765.0],
                         "t_ref": [590.0, 600.0, 600.0]})
    fig, ax = plt.subplots()
    ax.plot([4, 8], [8.0, 11.0])
    median, above = continuous_limit(ax, runs)
    bottom, top = ax.get_ylim()
    plt.close(fig)
    assert median == 12.0 and above == 1
    assert 12.0 < top < 13.0 and top - bottom < 10.0


def test_a_panel_of_many_terrains_draws_their_spread_not_a_line_each(monkeypatch):
    """Past MAX_TERRAIN_LINES terrains a gap panel draws, per N, the median, the middle half and the worst terrain
    (4 terrains at N = 3 with gaps 1..4 %: median 2.5, quartiles 1.75 and 3.25, worst 4), and one x where any
    terrain has no feasible result."""
    monkeypatch.setattr(fig_gap_module, "MAX_TERRAIN_LINES", 2)
    rows = pd.DataFrame({"instance": list("abcd") * 2, "terrain": list("abcd") * 2, "n": [3] * 4 + [5] * 4,
                         "gap_pct": [1.0, 2.0, 3.0, 4.0, 1.0, np.nan, np.nan, 2.0], "reached": 1, "runs": 1})
    fig, ax = plt.subplots()
    fig_gap_module.panel(ax, rows, "C0", 100.0)
    median, worst = ax.lines
    assert median.get_ydata()[0] == 2.5 and worst.get_ydata()[0] == 4.0
    band = ax.collections[0].get_paths()[0].vertices
    assert set(band[band[:, 0] == 3, 1]) == {1.75, 3.25}        # at N = 5 the two feasible terrains: 1.25, 1.75
    assert ax.collections[1].get_offsets()[:, 0].tolist() == [5.0]
    plt.close(fig)
