"""The problem-key cache: a warm grid expands to the same cells without building a terrain, and keys afresh
whenever the code, the parameters or M change; file sources are built every time."""
import json

import numpy as np
import pytest

from roverbench import problems
from roverbench.bench.grid import config as config_lib
from roverbench.bench.grid import expand as grid_lib
from roverbench.bench.grid import problem_keys
from roverbench.problems.terrain import sources as sources_lib
from support.harness import write_config

ZONES = 'zones = {place = {count = 2, radius = 150.0, seed = 1, on = "straight"}}\n'


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("ROVERBENCH_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache"


@pytest.fixture
def builds(monkeypatch):
    """The number of terrains built (every build goes through the source registry's build_terrain)."""
    count = []
    real = problems.build_terrain

    def counting(*args, **kwargs):
        count.append(args[0])
        return real(*args, **kwargs)
    monkeypatch.setattr(problems, "build_terrain", counting)
    return count


def expand(path):
    return grid_lib.expand(config_lib.load(path))


def zoned_config(path, relief=None):
    """Gaussian seeds 0 and 1 at N = 3, 5; seed 2 (with another relief if given) with two circles placed on its
    straight line."""
    third = '[[problems]]\nsource = "gaussian"\nseed = 2\n' + (f"relief = {relief}\n" if relief else "") + ZONES
    return write_config(path, ["sqp", "sa"], n=[3, 5], seeds=[0, 1], repetitions=2, extra=third)


def test_a_warm_cache_gives_the_same_cells_and_builds_no_terrain(tmp_path, cache_dir, builds):
    config = zoned_config(tmp_path / "grid.toml")
    cold = expand(config)
    assert len(builds) == 3 and (cache_dir / "problem-keys.json").exists()
    warm = expand(config)
    assert len(builds) == 3                                      # none built the second time
    assert warm.cells == cold.cells
    assert any("+constraints" in cell.kernels for cell in warm.cells)


def test_keys_from_the_cache_are_the_keys_of_the_built_problems(tmp_path, cache_dir):
    config = zoned_config(tmp_path / "grid.toml")
    expand(config)
    warm = expand(config)
    for cell in warm.cells:
        source, params, m = cell.recipe
        built = problems.make(source, n=cell.n, m=m, **json.loads(params))
        assert built.key == cell.problem_key                     # what a worker rebuilds, independently
    zoned = [p for key, p in warm.problems.items() if p.zones]   # built on access, from the recipe
    assert len(zoned) == 2 and all(p.key in warm.problems for p in zoned)


def test_a_code_change_or_other_parameters_key_afresh(tmp_path, cache_dir, builds, monkeypatch):
    expand(zoned_config(tmp_path / "a.toml"))
    assert len(builds) == 3
    expand(zoned_config(tmp_path / "b.toml", relief=150.0))     # one parameter of one terrain changed
    assert len(builds) == 4
    assert problem_keys.entry_key("gaussian", {"seed": 0}, 1000) != problem_keys.entry_key("gaussian", {"seed": 0},
                                                                                           400)
    monkeypatch.setattr(problem_keys, "_code", lambda: "edited")
    expand(zoned_config(tmp_path / "a.toml"))                    # the problems package edited
    assert len(builds) == 7


def test_file_and_session_sources_are_built_every_time(tmp_path, cache_dir, builds, terrain_file, monkeypatch):
    monkeypatch.setitem(sources_lib._SOURCES, "bowl", sources_lib._SOURCES["gaussian"].__class__(
        "bowl", lambda relief=100.0: problems.Terrain(np.linspace(0, 5000, 41), np.linspace(0, 2500, 21),
                                                      relief * np.ones((41, 21))), {"relief": 100.0}, "flat"))
    extra = f'[[problems]]\nsource = "file"\npath = "{terrain_file}"\n[[problems]]\nsource = "bowl"\n'
    config = write_config(tmp_path / "grid.toml", ["sqp"], seeds=[0], extra=extra)
    expand(config)
    expand(config)
    assert builds.count("file") == 2 and builds.count("bowl") == 2 and builds.count("gaussian") == 1


def test_an_unreadable_cache_is_ignored_and_replaced(tmp_path, cache_dir, builds):
    cache_dir.mkdir()
    (cache_dir / "problem-keys.json").write_text("{not json")
    config = zoned_config(tmp_path / "grid.toml")
    first = expand(config)
    assert len(builds) == 3 and expand(config).cells == first.cells and len(builds) == 3


def test_a_stale_entry_is_named_when_its_problem_is_rebuilt(tmp_path, cache_dir):
    config = write_config(tmp_path / "grid.toml", ["sqp"], seeds=[0])
    expand(config)
    path = cache_dir / "problem-keys.json"
    data = json.loads(path.read_text())
    (entry,) = data["entries"].values()
    entry["keys"]["3"] = "0123456789abcdef"
    path.write_text(json.dumps(data))
    grid = expand(config)
    with pytest.raises(RuntimeError, match="stale problem-key cache"):
        grid.problems["0123456789abcdef"]
