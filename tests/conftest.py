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
    """The continuous-reference cache (disk and memory) private to the test: for tests that count computations,
    write cache files or store records of their own."""
    monkeypatch.setenv("ROVERBENCH_CACHE", str(tmp_path))
    reference_cache.forget()
    yield tmp_path
    reference_cache.forget()


@pytest.fixture(scope="session")
def shared_reference_dir(tmp_path_factory):
    """One reference cache directory for the whole session (see reference_cache_shared)."""
    return tmp_path_factory.mktemp("reference-cache")


@pytest.fixture
def reference_cache_shared(shared_reference_dir, monkeypatch):
    """The reference cache shared by every test that only reads references: the cache is keyed by content
    (terrain, vehicle, endpoints, zones, method), so a terrain's reference is computed once per session, by
    whichever test asks first, and never taken from the user's cache."""
    monkeypatch.setenv("ROVERBENCH_CACHE", str(shared_reference_dir))
    reference_cache.forget()            # the in-process entries are reread from that directory only
    yield shared_reference_dir
    reference_cache.forget()


@pytest.fixture(scope="module")
def small_default_problem():
    """N = 3, M = 200 on the default gaussian terrain: cheap for solver tests."""
    return problems.make("gaussian", n=3, m=200, seed=0)


