"""Shared fixtures: tiny terrains made in the test, no downloads; the fixture modules of tests/support."""
import numpy as np
import pytest

from roverbench import problems
from roverbench.problems.reference import cache as reference_cache
from support.terrains import random_terrain

pytest_plugins = ["support.harness", "support.hostile"]     # their `plugins` and `hostile` fixtures


@pytest.fixture
def terrain_file(tmp_path):
    """A small terrain saved as a plain npz."""
    terrain = random_terrain(3, uniform=False)
    path = tmp_path / "dem.npz"
    np.savez(path, x=terrain.x, y=terrain.y, z=terrain.z)
    return path


@pytest.fixture
def reference_cache_in_tmp(tmp_path, monkeypatch):
    """The continuous-reference cache (disk and memory) private to the test."""
    monkeypatch.setenv("ROVERBENCH_CACHE", str(tmp_path))
    reference_cache.forget()
    yield tmp_path
    reference_cache.forget()


@pytest.fixture(scope="module")
def small_default_problem():
    """N = 3, M = 200 on the default gaussian terrain: cheap for solver tests."""
    return problems.make("gaussian", n=3, m=200, seed=0)


