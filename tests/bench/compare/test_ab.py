"""Same-machine timing: the A/B's paired test gates speed, noise alone does not, and an A/B that cannot run says so."""
import json

import numpy as np
import pandas as pd
import pytest

from roverbench.bench.compare import ab
from roverbench.bench.compare.comparison import compare_dirs, compare_runs
from support.compare_runs import DETERMINISTIC, STOCHASTIC, make_runs, write_runs


def timings(runs, slower=None, factor=1.0, noise=0.1, repetitions=5, seed=0):
    """An A/B table of `runs`' cells: both sides the cell's wall time with lognormal noise per timing, the
    candidate `factor` times slower on the cells of solver `slower`."""
    rng, rows = np.random.default_rng(seed), []
    for key, row in runs.set_index("key").iterrows():
        for repetition in range(repetitions):
            for side in ("baseline", "candidate"):
                scale = factor if side == "candidate" and row["solver"] == slower else 1.0
                rows.append({"key": key, "side": side, "repetition": repetition,
                             "seconds": row["wall_time"] * scale * rng.lognormal(0.0, noise)})
    return pd.DataFrame(rows)


@pytest.fixture(scope="module")
def runs():
    return make_runs().set_index("key", drop=False)


def test_a_solver_one_and_a_half_times_slower_in_the_ab_fails_the_gate(runs):
    comparison = compare_runs(runs, runs, timings=timings(runs, DETERMINISTIC[0], 1.5), timing="A/B, gated")
    assert comparison.exit_code == 1
    assert [(f.check, f.solver) for f in comparison.regressions] == [("speed", DETERMINISTIC[0])]
    assert comparison.regressions[0].current == pytest.approx(1.5, rel=0.1)


@pytest.mark.parametrize("seed", range(5))
def test_timing_noise_alone_never_fails_the_gate(runs, seed):
    comparison = compare_runs(runs, runs, timings=timings(runs, noise=0.3, seed=seed), timing="A/B, gated")
    assert comparison.exit_code == 0 and comparison.speed == []


def test_a_faster_solver_is_an_improvement(runs):
    comparison = compare_runs(runs, runs, timings=timings(runs, STOCHASTIC, 0.5), timing="A/B, gated")
    assert comparison.exit_code == 0 and [(f.solver, f.regression) for f in comparison.improvements] == [
        (STOCHASTIC, False)]


def test_without_a_clean_baseline_revision_speed_is_reported_and_says_why(tmp_path):
    store = write_runs(tmp_path / "store", make_runs())       # its meta.json names no commit
    comparison = compare_dirs(store, store, ab={"repetitions": 1})
    assert comparison.timing == "reported, never gated: no A/B (the baseline's meta.json names no commit)"
    dirty = {"git": {"commit": "0" * 40, "dirty": True}}
    with pytest.raises(ab.ABError, match="dirty checkout"):
        ab.baseline_revision(dirty)


def test_a_revision_tree_is_arranged_as_the_package_installs(tmp_path):
    source = tmp_path / "checkout"
    for folder in ("roverbench", *ab.SUBPACKAGES):
        (source / folder).mkdir(parents=True)
        (source / folder / "__init__.py").write_text(f"NAME = {folder!r}\n")
    tree = ab.arrange(source, tmp_path / "tree")
    assert sorted(p.relative_to(tree).as_posix() for p in tree.rglob("*.py")) == sorted(
        ["roverbench/__init__.py", *(f"roverbench/{name}/__init__.py" for name in ab.SUBPACKAGES)])


def test_timed_cells_are_the_deterministic_ones_and_one_seed_per_stochastic_instance(runs):
    cells = ab.timing_cells(runs)
    stochastic = [c for c in cells if c["solver"] == STOCHASTIC]
    assert len(cells) == (runs["solver"] != STOCHASTIC).sum() + 6 and {c["seed"] for c in stochastic} == {0}
    assert json.loads(json.dumps(cells)) == cells        # plain values: they cross to the timers as JSON


@pytest.mark.slow
def test_the_ab_of_this_revision_against_itself_runs_and_is_clean(tmp_path, small_default_problem):
    """Real timers: HEAD's tree against the installed checkout, two cells, two repetitions."""
    runs = make_runs().set_index("key", drop=False)
    cells = runs[runs["solver"] == DETERMINISTIC[0]].iloc[:2].assign(
        solver="sqp", problem_params=json.dumps({"seed": 0}), n=3, m=200, budget=200)
    table = ab.ab_timings(cells, {}, repetitions=2, revision="HEAD")
    assert len(table) == 2 * 2 * 2 and (table["seconds"] > 0).all()
    assert table.groupby("key")["mission_time"].nunique().eq(1).all()     # both sides solved the same problem
