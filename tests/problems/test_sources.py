"""Terrain sources: the spec's gaussian field, files, the Jacksboro DEM, and user registration."""
import io

import numpy as np
import pytest

from roverbench import problems
from roverbench.bench.run import run
from roverbench.problems.terrain import sources as sources_lib
from support.harness import install_plugin_package, runs


def test_gaussian_defaults_follow_the_spec():
    terrain = problems.build_terrain("gaussian", seed=0)[0]
    assert terrain.x.size == 201 and terrain.y.size == 101
    assert terrain.x[1] - terrain.x[0] == pytest.approx(25.0) and terrain.y1 == 2500.0
    assert terrain.z.mean() == pytest.approx(150.0) and terrain.z.std() == pytest.approx(5.0)


def test_gaussian_is_seeded_and_parameters_override():
    a = problems.build_terrain("gaussian", seed=4)[0]
    b = problems.build_terrain("gaussian", seed=4)[0]
    c = problems.build_terrain("gaussian", seed=5)[0]
    assert a.content_hash() == b.content_hash() != c.content_hash()
    small = problems.build_terrain("gaussian", seed=1, size_x=1000, size_y=500, cell=50, mean=10, relief=2)[0]
    assert small.z.shape == (21, 11) and small.z.std() == pytest.approx(2.0)


def test_straight_times_have_the_spec_magnitudes():
    """Spec: over seeds 0-9 the straight line takes ~560 s in the median (380-880 s)."""
    times = [problems.make("gaussian", n=1, seed=s, m=200).straight_time for s in range(10)]
    assert 500 < np.median(times) < 620 and 350 < min(times) and max(times) < 950


def test_file_source_round_trip(terrain_file):
    p = problems.from_file(terrain_file, n=3)
    with np.load(terrain_file) as data:
        np.testing.assert_array_equal(p.terrain.z, data["z"])
    assert p.spec["source"] == "file" and p.spec["params"]["path"] == str(terrain_file)


def test_jacksboro_is_metres_and_crossable():
    p = problems.make("jacksboro", n=6)
    t = p.terrain
    assert 9900 < t.x1 < 10100 and 4900 < t.y1 < 5100
    assert 70 < t.x[1] - t.x[0] < 80 and 90 < t.y[1] - t.y[0] < 95     # 3 arc-second cells in metres
    assert not p.evaluate(p.straight_line())["stalled"]


def test_unknown_source_and_parameter_are_named():
    with pytest.raises(problems.ProblemError, match="unknown terrain source 'moon'"):
        problems.make("moon", n=3)
    with pytest.raises(problems.ProblemError, match="unknown parameter.*smoothness"):
        problems.make("gaussian", n=3, smoothness=3)
    with pytest.raises(problems.ProblemError, match="seed must be a non-negative integer"):
        problems.make("gaussian", n=3, seed=-1)


@pytest.mark.parametrize("source, params, message", [
    ("gaussian", {"size_x": [1]}, "size_x must be a number or a string"),
    ("gaussian", {"mean": "x"}, "mean must be a finite number"),
    ("gaussian", {"mean": float("nan")}, "mean must be a finite number"),
    ("gaussian", {"relief": -1.0}, "relief must be a finite number >= 0"),
    ("jacksboro", {"vscale": "abc"}, "vscale must be a finite number > 0"),
    ("jacksboro", {"x_offset": "abc"}, "x_offset must be a finite number >= 0"),
    ("jacksboro", {"x_offset": 1e6}, "fewer than 4 nodes"),
])
def test_bad_source_parameters_are_named(source, params, message):
    with pytest.raises(problems.ProblemError, match=message):
        problems.make(source, n=3, **params)


def test_a_user_can_register_a_source():
    def bowl(depth=10.0):
        """A paraboloid bowl."""
        x, y = np.linspace(0, 1000, 11), np.linspace(0, 500, 6)
        return problems.Terrain(x, y, depth * ((x[:, None] - 500) ** 2 + (y[None] - 250) ** 2) / 500 ** 2)

    problems.register_source("bowl_test", bowl)
    assert problems.sources()["bowl_test"].params == {"depth": 10.0}
    assert problems.make("bowl_test", n=2, depth=5.0).spec["params"] == {"depth": 5.0}


def test_any_callable_registers_without_a_docstring():
    class Bowl:
        def __call__(self, depth=10.0):
            x, y = np.linspace(0, 5000, 11), np.linspace(0, 2500, 6)
            return problems.Terrain(x, y, depth * np.add.outer((x - 2500) ** 2, (y - 1250) ** 2) / 2500 ** 2)
    problems.register_source("t-bowl", Bowl())
    assert problems.sources()["t-bowl"].doc == "" and problems.sources()["t-bowl"].params == {"depth": 10.0}
    assert problems.make("t-bowl", n=3, depth=0.0).straight_time == pytest.approx(5000 / 10.0)
    with pytest.raises(problems.ProblemError, match="not a callable"):
        problems.register_source("t-nothing", 3)


FLAT_SOURCE = '''
import numpy as np
from roverbench import problems


def flat(height=100.0):
    x, y = np.linspace(0, 2000, 9), np.linspace(0, 1000, 5)
    return problems.Terrain(x, y, np.full((9, 5), height))
'''


def test_an_installed_package_declares_a_source_that_a_grid_runs_on(tmp_path, monkeypatch):
    """The entry-point group roverbench.sources: the client and its workers both find the source."""
    install_plugin_package(tmp_path / "pkg", monkeypatch, "rbflatsource", FLAT_SOURCE, "t-flat",
                           group="roverbench.sources", target="flat")
    sources_lib._entry_point_sources.cache_clear()
    assert "t-flat" in problems.sources()
    config = tmp_path / "grid.toml"
    config.write_text('n = [3]\nsolvers = ["sqp"]\nreference = false\n[[problems]]\nsource = "t-flat"\n')
    run(config, out=tmp_path / "store", stream=io.StringIO(), out_stream=io.StringIO())
    rows = runs(tmp_path / "store")
    assert rows["straight_time"].tolist() == [pytest.approx(2000 / 10.0)] and rows["status"].tolist() == ["converged"]
