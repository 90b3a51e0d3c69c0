"""Shared fixtures: tiny terrains made in the test, no downloads."""
import numpy as np
import pytest

import problems


def random_terrain(seed, nx=12, ny=9, uniform=True):
    """A small seeded terrain with ~5 m relief on a 5 x 2.5 km map (optionally non-uniform axes)."""
    rng = np.random.default_rng(seed)
    if uniform:
        x, y = np.linspace(0, 5000, nx), np.linspace(0, 2500, ny)
    else:
        x = np.concatenate(([0.0], np.sort(rng.uniform(100, 4900, nx - 2)), [5000.0]))
        y = np.concatenate(([0.0], np.sort(rng.uniform(100, 2400, ny - 2)), [2500.0]))
    return problems.Terrain(x, y, 150 + 5 * rng.standard_normal((nx, ny)))


@pytest.fixture
def terrain_file(tmp_path):
    """A small terrain saved as a plain npz."""
    terrain = random_terrain(3, uniform=False)
    path = tmp_path / "dem.npz"
    np.savez(path, x=terrain.x, y=terrain.y, z=terrain.z)
    return path
