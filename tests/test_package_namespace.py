"""The install is one import package, roverbench, with the folders as its subpackages."""
import subprocess
import sys
import zipfile

import pytest

import roverbench
from roverbench import problems, solvers


def test_public_api_is_the_subpackages_own():
    assert roverbench.make is problems.make and roverbench.Plugin is solvers.Plugin
    assert roverbench.make("gaussian", n=3, relief=0.0).mission_time([1250.0] * 3) > 0
    assert all(hasattr(roverbench, name) for name in roverbench.__all__)


@pytest.mark.slow   # builds a wheel (pip, setuptools): packaging changes rarely, CI runs it
def test_wheel_holds_only_the_roverbench_package(tmp_path):
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps",
                    "-w", str(tmp_path), "."], check=True, capture_output=True)
    wheel, = tmp_path.glob("roverbench-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    tops = {name.split("/")[0] for name in names if not name.split("/")[0].endswith(".dist-info")}
    assert tops == {"roverbench"}
    for module in ("problems/kernels/seed.py", "solvers/plugin.py", "bench/cli/main.py", "bench/cli/run.py",
                   "reports/build.py", "bench/configs/seed.toml"):
        assert f"roverbench/{module}" in names
    entry_points = next(n for n in names if n.endswith("entry_points.txt"))
    assert "roverbench.bench.cli.main:entry" in zipfile.ZipFile(wheel).read(entry_points).decode()
