"""Bad configs are rejected before any cell runs, with one error naming the key; an existing store is untouched."""
import dataclasses
import io
import json
import math
import textwrap
from pathlib import Path

import pandas as pd
import pyarrow as pa
import pytest

from roverbench import bench, problems
from roverbench.bench.cli import main as cli
from roverbench.bench.grid import config as config_lib
from roverbench.bench.grid import expand as grid_lib
from roverbench.bench.results.store import Store
from support.harness import write_config

CONFIGS = Path(bench.__file__).parent / "configs"      # the shipped configs, package data of roverbench.bench
GOOD = textwrap.dedent("""\
    n = [3, 4]
    solvers = ["sqp", "sa"]
    repetitions = 3
    reference = false
    [[problems]]
    source = "gaussian"
    seed = [0, 1]
    """)

BAD = [
    # (what, config text, the key the message must name)
    ("unknown top-level key", "wrokers = 2\n" + GOOD, "config key 'wrokers'"),
    ("unknown solver", GOOD.replace('"sa"]', '"no-such-solver"]'), "solvers[1]"),
    ("unknown solver option", GOOD.replace('"sa"]', '"sa[bogus=1]"]'), "solvers[1]"),
    ("unknown problem param", GOOD + "sede = 3\n", "problems[0].sede"),
    ("unknown problem source", GOOD.replace('"gaussian"', '"moon"'), "problems[0].source"),
    ("empty N axis", GOOD.replace("n = [3, 4]", "n = []"), "'n'"),
    ("empty param axis", GOOD.replace("seed = [0, 1]", "seed = []"), "problems[0].seed"),
    ("empty solver list", GOOD.replace('solvers = ["sqp", "sa"]', "solvers = []"), "solvers"),
    ("N below 1", GOOD.replace("n = [3, 4]", "n = [0, 4]"), "n[0]"),
    ("M below 2", "m = [1000, 1]\n" + GOOD, "m[1]"),
    ("repeated M", "m = [500, 500]\n" + GOOD, "'m'"),
    ("bad param value", GOOD.replace("seed = [0, 1]", "seed = [0, -1]"), "problems[0] (seed=-1)"),
    ("bad gradient", 'gradient = "central"\n' + GOOD, "gradient"),
    ("bad timeout", "timeout = -1\n" + GOOD, "timeout"),
    ("bad memory limit", 'memory = "lots"\n' + GOOD, "config key 'memory'"),
    ("bad budget", 'budget = "lots"\n' + GOOD, "budget"),
    ("zero budget per waypoint", 'budget = "0*N"\n' + GOOD, "budget"),
    ("the old budget word", 'budget = "default"\n' + GOOD, "budget"),
    ("repeated solver", GOOD.replace('"sa"]', '"sqp"]'), "solvers[1]"),
    ("iterates of a solver not in the grid", GOOD + '[iterates]\nsolver = "quasi-newton"\n', "iterates.solver"),
    ("not TOML", GOOD + "n = \n", "TOML"),
]


@pytest.mark.parametrize("what, text, key", BAD, ids=[b[0] for b in BAD])
def test_bad_config_names_the_key(what, text, key):
    with pytest.raises(config_lib.ConfigError) as error:
        grid_lib.expand(config_lib.parse(text))
    assert key in str(error.value)
    assert "\n" not in str(error.value)


def _snapshot(root):
    return {p.relative_to(root): (p.stat().st_mtime_ns, p.read_bytes() if p.is_file() else None)
            for p in sorted(root.rglob("*"))}


def test_rejected_run_exits_2_and_leaves_the_store_untouched(tmp_path, capsys):
    store = tmp_path / "store"
    s = Store(store).open()
    s.write([{"key": "k1", "status": "converged", "solver": "sqp", "mission_time": 500.0}])
    s.write_meta({"config_name": "earlier"})
    s.close()
    before = _snapshot(store)
    for i, (what, text, key) in enumerate(BAD):
        path = tmp_path / f"bad{i}.toml"
        path.write_text(text)
        assert cli.main(["run", str(path), "--out", str(store)]) == 2, what
        assert key in capsys.readouterr().err, what
    good = write_config(tmp_path / "good.toml", ["sqp"])
    assert cli.main(["run", str(good), "--out", str(store), "--workers", "0"]) == 2
    assert cli.main(["run", str(good), "--out", str(store), "--scheduler", "tcp://x:1"]) == 2
    assert cli.main(["run", str(tmp_path / "missing.toml"), "--out", str(store)]) == 2
    assert _snapshot(store) == before


def test_a_directory_that_is_not_a_store_is_refused(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    good = write_config(tmp_path / "good.toml", ["sqp"])
    assert cli.main(["run", str(good), "--out", str(tmp_path)]) == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["good.toml", "notes.txt"]


def test_good_config_expands_to_the_declared_cells():
    grid = grid_lib.expand(config_lib.parse(GOOD))
    # 2 terrains x 2 N x (sqp once + sa 3 seeds) = 16 cells with distinct keys
    assert len(grid.cells) == 16 and len({c.key for c in grid.cells}) == 16
    assert sorted({c.seed for c in grid.cells if c.solver == "sa"}) == [0, 1, 2]
    assert {c.seed for c in grid.cells if c.solver == "sqp"} == {0}
    assert {c.budget for c in grid.cells if c.solver == "sa" and c.n == 4} == {3000 * 4}
    assert not any(c.record_iterates for c in grid.cells)


def test_m_is_a_grid_axis_whose_default_keeps_the_keys():
    """M = [1000, 3000]: every cell once per M, keyed apart; the M = 1000 cells are the default grid's."""
    default = grid_lib.expand(config_lib.parse(GOOD))
    both = grid_lib.expand(config_lib.parse("m = [1000, 3000]\n" + GOOD))
    assert len(both.cells) == 2 * len(default.cells) and len({c.key for c in both.cells}) == len(both.cells)
    assert {c.key for c in both.cells if c.m == 1000} == {c.key for c in default.cells}
    assert {both.problems[c.problem_key].m for c in both.cells if c.m == 3000} == {3000}


@pytest.mark.parametrize("budget, sqp_n4, sa_n4", [('"3000*N"', 12000, 12000), ('"700 * n"', 2800, 2800),
                                                    ("999", 999, 999), ('"paper"', 2000, 12000)])
def test_the_budget_is_one_rule_for_every_solver(budget, sqp_n4, sa_n4):
    cells = grid_lib.expand(config_lib.parse(f"budget = {budget}\n" + GOOD)).cells
    assert {c.budget for c in cells if c.n == 4 and c.solver == "sqp"} == {sqp_n4}
    assert {c.budget for c in cells if c.n == 4 and c.solver == "sa"} == {sa_n4}


def test_content_key_is_stable_and_sensitive():
    base = {c.key for c in grid_lib.expand(config_lib.parse(GOOD)).cells}
    assert base == {c.key for c in grid_lib.expand(config_lib.parse("# a comment\n" + GOOD)).cells}
    for changed in (GOOD.replace("n = [3, 4]", "n = [3, 5]"), "budget = 77\n" + GOOD,
                    'gradient = "fd"\n' + GOOD, "m = 500\n" + GOOD, GOOD.replace('"sa"]', '"sa[t0=0.5]"]'),
                    GOOD + "relief = 6.0\n"):
        keys = {c.key for c in grid_lib.expand(config_lib.parse(changed)).cells}
        assert keys != base


@pytest.mark.parametrize("label, placement, formulation", [("sqp", None, "waypoints"), ("sa[t0=0.5]", None, "free"),
                                                           ("nlopt:LD_MMA", "on-optimum-2", "waypoints")])
def test_a_key_template_gives_content_keys_json(label, placement, formulation):
    """The template fills the cell's fields into JSON encoded once; the key is the hash of the whole dict's JSON,
    encoded here each time (the definition every stored key, the baseline's included, was made by)."""
    import hashlib

    from roverbench import solvers
    from roverbench.bench.cell.charges import CHARGES_VERSION

    plugin, options = solvers.resolve(label)
    template = grid_lib.KeyTemplate(plugin, options, "exact", placement, formulation)
    for problem_key, seed, budget in [("0123456789abcdef0123", 0, 1500), ('a "quoted" {key}', 7, 3)]:
        fields = {"problem": problem_key, "solver": plugin.name, "options": options, "version": str(plugin.version),
                  "seed": seed, "budget": budget, "gradient": "exact", "charges": CHARGES_VERSION}
        fields |= ({"placement": placement} if placement is not None else {}) | (
            {"formulation": formulation} if formulation != "waypoints" else {})
        blob = json.dumps(fields, sort_keys=True, default=str)
        assert template.key(problem_key, seed, budget) == hashlib.sha256(blob.encode()).hexdigest()[:20]


def test_iterates_select_cells_by_solver_and_n():
    text = GOOD.replace('"sa"]', '"sa", "quasi-newton"]') + '[iterates]\nsolver = "quasi-newton"\nn = 4\n'
    chosen = [c for c in grid_lib.expand(config_lib.parse(text)).cells if c.record_iterates]
    assert sorted((c.solver, c.n, c.terrain_seed) for c in chosen) == [("quasi-newton", 4, 0), ("quasi-newton", 4, 1)]


def test_progress_line_counts_and_summary(tmp_path):
    from roverbench.bench.progress import Progress, summary_table

    cells = grid_lib.expand(config_lib.parse(GOOD)).cells
    stream = io.StringIO()
    progress = Progress(cells, skipped=2, stream=stream, every=0)
    progress.update(cells[0], "converged")
    progress.update(cells[1], "timeout")
    progress.draw()
    assert "[2/16 cells" in stream.getvalue() and "failures 1" in stream.getvalue() and "2 stored" in stream.getvalue()
    rows = pa.Table.from_pylist([
        {"key": "a", "solver": "sqp", "status": "converged", "improvement": 2.0, "improvement_pct": 1.0,
         "wall_time": 0.5},
        {"key": "b", "solver": "sqp", "status": "error", "improvement": None, "improvement_pct": float("nan"),
         "wall_time": 0.1},
        {"key": "c", "solver": "sa", "status": "converged", "improvement": 9.0, "improvement_pct": 9.0,
         "wall_time": 9.0}])
    table = summary_table(rows, only={"a", "b"})     # c is another grid's cell
    assert table.splitlines()[0].startswith("medians") and len(table.splitlines()) == 4
    assert table.splitlines()[3].split() == ["sqp", "2", "1", "2.000", "1.000", "0.3000"]


def test_the_eta_is_the_pending_estimates_at_each_solvers_measured_rate():
    from roverbench.bench.progress import Progress

    sqp, sa = (dataclasses.replace(grid_lib.expand(config_lib.parse(GOOD)).cells[0], solver=name, key=name + str(i),
                                   cost=cost) for i, (name, cost) in enumerate([("sqp", 1.0), ("sa", 2.0)]))
    cells = [sqp, dataclasses.replace(sqp, key="sqp-2"), sa, dataclasses.replace(sa, key="sa-2")]
    progress = Progress(cells, stream=io.StringIO(), slots=2)
    assert math.isnan(progress.eta()) and "starting workers" in progress.line()
    progress.update(cells[0], "converged", seconds=3.0)         # sqp: 3 s per unit; sa: the overall 3 s too
    assert progress.eta() == pytest.approx((1.0 * 3.0 + 2 * 2.0 * 3.0) / 2)
    progress.update(cells[2], "converged", seconds=1.0)         # sa's own rate now: 0.5 s per unit
    assert progress.eta() == pytest.approx((1.0 * 3.0 + 2.0 * 0.5) / 2)
    assert "cells/s" in progress.line()


def test_the_progress_line_ends_with_the_clusters_workers_by_state():
    from roverbench.bench.execution.cluster import DaskExecutor, _Worker
    from roverbench.bench.progress import Progress

    executor = DaskExecutor(workers=4, timeout=10.0)
    assert executor.workers_state() == "workers none yet"
    executor._workers = {f"w{i}": _Worker(f"w{i}", 1, state) for i, state in
                         enumerate(["ready", "refused", "ready", "replacing", "ready"])}
    progress = Progress(grid_lib.expand(config_lib.parse(GOOD)).cells, stream=io.StringIO(),
                        workers=executor.workers_state)
    assert progress.line().endswith("ETA --:--  workers 3 ready, 1 replacing, 1 refused")
    assert not Progress([], stream=io.StringIO()).line().endswith("refused")     # the local executor: no such part


@pytest.mark.parametrize("name, cells", [("seed", 650), ("quick", 272), ("full", 774), ("suite", 561),
                                         ("physics", 792), ("zoned", 64),
                                         pytest.param("scale", 135, marks=pytest.mark.slow)])
def test_shipped_configs_validate(name, cells):
    # seed: 10 terrains x 13 N x 5 schemes; quick: 4 terrains x 2 N x (10 deterministic + 24 sa seeds);
    # full: 6 problems x 3 N x (24 deterministic + 3 seeds x 7 stochastic [sa, dual_annealing, DE, 4 NLopt]);
    # suite: 11 problems x 3 N x (9 deterministic + 2 seeds x 4 stochastic [sa, dual_annealing, DE, DE tuned]);
    # zoned: 4 terrains x 2 N x (4 deterministic + 4 sa seeds); scale: 3 maps x 5 N x 3 M x 3 solvers (slow: its
    # largest map, 8 M nodes, takes seconds to build when the problem-key cache is cold)
    grid = grid_lib.expand(config_lib.load(CONFIGS / f"{name}.toml"))
    assert len(grid.cells) == cells


def test_full_config_covers_every_solver_family():
    from roverbench import solvers

    grid = grid_lib.expand(config_lib.load(CONFIGS / "full.toml"))
    built_in = {p.family for name, p in solvers.available().items() if solvers.origin(name).startswith("built in")
                and p.formulation == "waypoints"}      # the planners: the free formulation, an optional extra
    assert {c.solver_family for c in grid.cells} == built_in


def test_problem_tables_pose_vehicle_and_endpoints():
    """vehicle (a table or a list of tables), start_y and goal_y reach problems.make and the cell keys."""
    text = GOOD.replace('solvers = ["sqp", "sa"]', 'solvers = ["sqp"]') + textwrap.dedent("""\
        start_y = 500.0
        goal_y = [1000.0, 2000.0]
        vehicle = [{torque = 50.0}, {v0 = 8.0}]
        """)
    grid = grid_lib.expand(config_lib.parse(text))
    assert len(grid.cells) == 2 * 2 * 2 * 2          # seeds x goal_y x vehicles x N
    problems_built = list(grid.problems.values())
    assert {p.start[1] for p in problems_built} == {500.0}
    assert {p.goal[1] for p in problems_built} == {1000.0, 2000.0}
    assert {(p.vehicle.torque, p.vehicle.v0) for p in problems_built} == {(50.0, 10.0), (None, 8.0)}
    assert len({c.key for c in grid.cells}) == len(grid.cells)


@pytest.mark.parametrize("extra, key", [
    ("vehicle = {mass = 3}\n", "problems[0].vehicle"),
    ("vehicle = 3\n", "problems[0].vehicle"),
    ("start_y = -10.0\n", "start y = -10.0 is off the map"),
])
def test_bad_vehicle_or_endpoints_name_the_key(extra, key):
    with pytest.raises(config_lib.ConfigError, match=key.replace("[", r"\[").replace("]", r"\]")):
        grid_lib.expand(config_lib.parse(GOOD + extra))


def test_a_posed_grid_runs_and_its_workers_rebuild_the_same_problems(tmp_path):
    """The cell recipe carries the pose, so a worker's rebuilt problem has the grid's key (else an error row)."""
    config = write_config(tmp_path / "posed.toml", ["sqp"], extra="start_y = 500.0\nvehicle = {torque = 50.0}\n")
    assert cli.main(["run", str(config), "--out", str(tmp_path / "store"), "--workers", "1"]) == 0
    row = pd.read_parquet(tmp_path / "store" / "runs").iloc[0]
    expected = problems.make("gaussian", n=3, seed=0, start_y=500.0, vehicle={"torque": 50.0})
    assert row.status == "converged" and row.straight_time == expected.straight_time
    assert row.mission_time == pytest.approx(expected.mission_time(row.y), rel=1e-12)


def test_zones_in_a_problems_table_pose_and_sweep_zone_sets():
    one = '[{circle = [2500.0, 1250.0, 200.0]}]'
    two = '[[{circle = [2500.0, 1250.0, 200.0]}], [{polygon = [[1000.0, 1000.0], [1500.0, 1000.0], [1200.0, 1600.0]]}]]'
    plain = {c.key for c in grid_lib.expand(config_lib.parse(GOOD)).cells}
    single = grid_lib.expand(config_lib.parse(GOOD + f"zones = {one}\n"))
    swept = grid_lib.expand(config_lib.parse(GOOD + f"zones = {two}\n"))
    assert len(swept.cells) == 2 * len(single.cells) and not plain & {c.key for c in single.cells}
    assert all(p.n_constraints == (p.n + 1) for p in single.problems.values())
    assert '"zones"' in single.cells[0].problem_params
    with pytest.raises(config_lib.ConfigError, match="zones.*not convex"):
        config_lib.parse(GOOD + "zones = [{polygon = [[0, 0], [1, 0], [0, 1], [1, 1]]}]\n")


def test_placed_zones_are_seeded_concrete_circles_on_the_chosen_path():
    text = GOOD + 'zones = [{place = {count = 3, radius = 120.0, seed = 5, on = "straight"}}, []]\n'
    grid = grid_lib.expand(config_lib.parse(text))
    again = grid_lib.expand(config_lib.parse(text))
    assert [c.key for c in grid.cells] == [c.key for c in again.cells]
    zoned = [p for p in grid.problems.values() if p.zones]
    assert zoned and all(p.n_constraints == 3 * (p.n + 1) for p in zoned)
    for p in zoned:
        line = p.straight_line()
        assert p.max_violation(line) == pytest.approx(120.0)       # centres on the straight line
        xs = sorted(z["circle"][0] for z in p.zone_specs)
        assert min(b - a for a, b in zip(xs, xs[1:])) >= 240.0     # a diameter apart
    with pytest.raises(config_lib.ConfigError, match="place takes"):
        config_lib.parse(GOOD + "zones = {place = {count = 3, size = 1}}\n")


@pytest.mark.parametrize("text, hint", [
    ("wrokers = 2\n" + GOOD, "did you mean 'workers'?"),
    (GOOD.replace("solvers =", "solver ="), "did you mean 'solvers'?"),
    (GOOD + "sede = 3\n", "did you mean 'seed'?"),
])
def test_a_misspelt_key_gets_the_closest_known_one(text, hint):
    with pytest.raises(config_lib.ConfigError, match=hint):
        config_lib.parse(text)


def test_a_relative_terrain_path_is_the_config_files_own(tmp_path, terrain_file, monkeypatch):
    folder = tmp_path / "configs"
    folder.mkdir()
    (folder / "dem.npz").write_bytes(terrain_file.read_bytes())
    config = folder / "grid.toml"
    config.write_text('n = [3]\nsolvers = ["sqp"]\nreference = false\n[[problems]]\nsource = "file"\n'
                      'path = "dem.npz"\n')
    monkeypatch.chdir(tmp_path)             # elsewhere: the path is still found, and stored absolute
    [axis] = config_lib.load(config).problems
    assert axis.params["path"] == (str(folder / "dem.npz"),)
    [cell] = grid_lib.expand(config_lib.load(config)).cells
    assert json.loads(cell.problem_params)["path"] == str(folder / "dem.npz")


def test_the_free_formulation_is_an_axis_that_keys_only_its_own_cells():
    """formulation = ["waypoints", "free"]: a waypoint solver once per formulation, a planner in the free one only;
    the waypoint cells keep the keys of a grid without the axis."""
    base = 'n = [3]\nm = 200\nsolvers = ["sqp", "rrtstar"]\nreference = false\n[[problems]]\nsource = "gaussian"\n'
    both = grid_lib.expand(config_lib.parse('formulation = ["waypoints", "free"]\n' + base))
    cells = {(c.solver, c.formulation): c.key for c in both.cells}
    assert set(cells) == {("sqp", "waypoints"), ("sqp", "free"), ("rrtstar", "free")}
    plain = grid_lib.expand(config_lib.parse(base.replace('"sqp", "rrtstar"', '"sqp"')))
    assert [c.key for c in plain.cells] == [cells["sqp", "waypoints"]] != [cells["sqp", "free"]]


@pytest.mark.parametrize("extra, message", [
    ('solvers = ["rrtstar"]\n', "answers formulation = \"free\" only"),
    ('solvers = ["sqp"]\nformulation = "curved"\n', "expected one of waypoints, free"),
    ('solvers = ["sqp"]\nformulation = ["free", "free"]\n', "repeated value"),
])
def test_a_bad_formulation_is_one_line_naming_it(extra, message):
    text = 'n = [3]\nm = 200\nreference = false\n' + extra + '[[problems]]\nsource = "gaussian"\n'
    with pytest.raises(config_lib.ConfigError, match=message):
        grid_lib.expand(config_lib.parse(text))
